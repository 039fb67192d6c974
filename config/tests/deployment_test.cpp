#include "rotorlab/config/deployment.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <string_view>

#include "config_error_of.hpp"
#include "rotorlab/config/error.hpp"

using rotorlab::config::ConfigError;
using rotorlab::config::SimMode;
using rotorlab::config::Deployment;
using rotorlab::config::ParseDeployment;

namespace {
const char* kMinimal = R"([rig]
name = "bench"
controller = "pid"

[controllers.pid]
plugin = "trms_pid"
)";

// Parse `text`; expect a ConfigError and return it.
ConfigError ErrorOf(const std::string& text) {
  return rotorlab::config::testing::ConfigErrorOf([&] { (void)ParseDeployment(text, "test.toml"); }, text);
}
}  // namespace

TEST(Deployment, ShippedTrmsSimConfigLoads) {
  const Deployment d = rotorlab::config::LoadDeployment(std::string(ROTORLAB_SOURCE_DIR) + "/config/trms-sim.toml");
  EXPECT_EQ(d.rig.name, "trms");
  EXPECT_EQ(d.rig.plant, "trms");
  ASSERT_EQ(d.rig.reference.size(), 2u);
  EXPECT_DOUBLE_EQ(d.executive.rate_hz, 1000.0);
  ASSERT_NE(d.FindController("pid"), nullptr);
  EXPECT_EQ(d.FindController("pid")->plugin, "trms_pid");
  EXPECT_EQ(d.sim.initial_state.size(), 6u);
  EXPECT_EQ(d.hash.size(), 16u);
}

TEST(Deployment, DefaultsFillWhatIsNotWritten) {
  const Deployment d = ParseDeployment(kMinimal, "test.toml");
  EXPECT_DOUBLE_EQ(d.executive.rate_hz, 1000.0);
  EXPECT_TRUE(d.rig.reference.empty());  // zeros, one per output of the plant
  EXPECT_EQ(d.sim.mode, SimMode::kRealtime);
  EXPECT_EQ(d.sim.seed, 1u);
  EXPECT_TRUE(d.plant.options.empty());
  EXPECT_EQ(d.plant.table, "trms");
  EXPECT_EQ(d.telemetry.state_decimation, 10);
  EXPECT_FALSE(d.rt.allow_non_rt);
}

TEST(Deployment, IntegersAreAcceptedWhereNumbersAreExpected) {
  const Deployment d = ParseDeployment(std::string(kMinimal) + "[executive]\nrate_hz = 500\n", "test.toml");
  EXPECT_DOUBLE_EQ(d.executive.rate_hz, 500.0);
}

TEST(Deployment, UnknownKeyNamesFileLineAndKey) {
  const auto e = ErrorOf(std::string(kMinimal) + "[executive]\nrate_hz = 500\nrate_hzz = 1000\n");
  EXPECT_EQ(e.file(), "test.toml");
  EXPECT_EQ(e.line(), 9);
  EXPECT_EQ(e.key(), "executive.rate_hzz");
  EXPECT_NE(std::string(e.what()).find("unknown key"), std::string::npos) << e.what();
  EXPECT_EQ(std::string(e.what()).rfind("test.toml:9: key 'executive.rate_hzz'", 0), 0u) << e.what();
}

TEST(Deployment, UnknownTopLevelTableIsRefused) {
  const auto e = ErrorOf(std::string(kMinimal) + "[telemetryy]\nstate_decimation = 5\n");
  EXPECT_EQ(e.key(), "telemetryy");
  EXPECT_EQ(e.line(), 7);
}

TEST(Deployment, WrongTypeSaysWhatWasExpectedAndWhatWasFound) {
  const auto e = ErrorOf(std::string(kMinimal) + "[executive]\nrate_hz = \"fast\"\n");
  EXPECT_EQ(e.key(), "executive.rate_hz");
  EXPECT_EQ(e.line(), 8);
  const std::string msg = e.what();
  EXPECT_NE(msg.find("expected a number in [1, 20000] (Hz)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("got string \"fast\""), std::string::npos) << msg;
}

TEST(Deployment, OutOfRangeValueIsRefused) {
  const auto e = ErrorOf(std::string(kMinimal) + "[rt]\npriority = 120\n");
  EXPECT_EQ(e.key(), "rt.priority");
  EXPECT_NE(std::string(e.what()).find("an integer in [0, 99]"), std::string::npos) << e.what();
}

TEST(Deployment, LengthsAreCheckedAgainstThePlant) {
  const Deployment d = ParseDeployment(R"([rig]
name = "bench"
controller = "pid"
reference = [0.1, 0.2, 0.3]
[controllers.pid]
plugin = "trms_pid"
)", "test.toml");
  const std::array<std::string_view, 2> outputs{"az", "el"};
  const std::array<std::string_view, 1> disturbances{"el_torque_nm"};
  const std::array<std::string_view, 2> inputs{"main", "tail"};
  const auto e = rotorlab::config::testing::ConfigErrorOf([&] { rotorlab::config::CheckAgainstPlant(d, 6, outputs, disturbances, inputs); }, "reference");
  EXPECT_EQ(e.key(), "rig.reference");
  EXPECT_EQ(e.line(), 4);
  EXPECT_NE(std::string(e.what()).find("expected 2 values, one per output of trms (az, el), got 3"), std::string::npos) << e.what();
  const Deployment bad_channel = ParseDeployment(std::string(kMinimal) + "[sim.sensors.pitch]\nnoise_std = 0.1\n", "test.toml");
  const auto channel =
      rotorlab::config::testing::ConfigErrorOf([&] { rotorlab::config::CheckAgainstPlant(bad_channel, 6, outputs, disturbances, inputs); }, "sim.sensors.pitch");
  EXPECT_EQ(channel.key(), "sim.sensors.pitch");
  EXPECT_EQ(channel.line(), 7);
}

TEST(Deployment, SimulatorSections) {
  const Deployment d = ParseDeployment(std::string(kMinimal) + R"([sim]
seed = 42
actuator_delay_ms = 2
[sim.sensors.el]
noise_std = 0.01
quantum = 0.0015
[sim.sensors.az]
rate_hz = 15
delay_ms = 3
[[sim.disturbances]]
input = "el_torque_nm"
start_s = 27
duration_s = 0.2
value = 0.05
[[sim.faults]]
kind = "out_of_range"
channel = "el"
start_s = 5
value = 9
[[sim.faults]]
kind = "intermittent"
probability = 0.25
)", "test.toml");
  EXPECT_EQ(d.sim.seed, 42u);
  EXPECT_EQ(d.sim.actuator_delay_ms, 2.0);
  ASSERT_EQ(d.sim.sensors.size(), 2u);
  EXPECT_EQ(d.sim.sensors[0].name, "az");  // tables come sorted by name
  EXPECT_EQ(d.sim.sensors[0].rate_hz, 15.0);
  EXPECT_EQ(d.sim.sensors[0].delay_ms, 3.0);
  EXPECT_EQ(d.sim.sensors[1].name, "el");
  EXPECT_EQ(d.sim.sensors[1].quantum, 0.0015);
  ASSERT_EQ(d.sim.disturbances.size(), 1u);
  EXPECT_EQ(d.sim.disturbances[0].line, 16);
  EXPECT_EQ(d.sim.disturbances[0].value, 0.05);
  ASSERT_EQ(d.sim.faults.size(), 2u);
  EXPECT_EQ(d.sim.faults[0].kind, "out_of_range");
  EXPECT_EQ(d.sim.faults[1].probability, 0.25);
  EXPECT_TRUE(d.sim.faults[1].channel.empty());
  // An out_of_range fault needs its value; an unknown fault kind lists the known ones.
  auto e = ErrorOf(std::string(kMinimal) + "[[sim.faults]]\nkind = \"out_of_range\"\nchannel = \"el\"\n");
  EXPECT_EQ(e.key(), "sim.faults[0].value");
  e = ErrorOf(std::string(kMinimal) + "[[sim.faults]]\nkind = \"melted\"\n");
  EXPECT_NE(std::string(e.what()).find("\"stuck\""), std::string::npos) << e.what();
}

TEST(Deployment, PlantTableKeepsOptionsNominalAndScale) {
  const Deployment d = ParseDeployment(std::string(kMinimal) + R"([trms]
model = "TA"
[trms.nominal]
k_v = 0.01
[trms.scale]
E = 1.1
)", "test.toml");
  ASSERT_EQ(d.plant.options.size(), 1u);
  EXPECT_EQ(d.plant.options[0].key, "model");
  EXPECT_EQ(d.plant.options[0].line, 8);
  ASSERT_EQ(d.plant.nominal.size(), 1u);
  EXPECT_EQ(d.plant.nominal[0].line, 10);
  ASSERT_EQ(d.plant.scale.size(), 1u);
  const auto converted = rotorlab::config::PlantSettingError(d, rotorlab::SettingError("nominal.k_v", 10, "bad"));
  EXPECT_EQ(converted.key(), "trms.nominal.k_v");
  EXPECT_EQ(std::string(converted.what()), "test.toml:10: key 'trms.nominal.k_v': bad");
  // Another plant's table is refused.
  const auto e = ErrorOf(std::string(kMinimal) + "[ce150]\ngyro_sign = -1\n");
  EXPECT_EQ(e.key(), "ce150");
}

TEST(Deployment, LockstepNeedsBothSidesAndOneRate) {
  auto e = ErrorOf(std::string(kMinimal) + "[executive]\ntiming = \"lockstep\"\n");
  EXPECT_EQ(e.key(), "sim.mode");
  e = ErrorOf(std::string(kMinimal) + "[executive]\ntiming = \"lockstep\"\n[sim]\nmode = \"lockstep\"\nrate_hz = 500\n");
  EXPECT_EQ(e.key(), "sim.rate_hz");
  const Deployment d = ParseDeployment(std::string(kMinimal) + "[executive]\ntiming = \"lockstep\"\n[sim]\nmode = \"lockstep\"\n", "test.toml");
  EXPECT_EQ(d.sim.mode, SimMode::kLockstep);
}

TEST(Deployment, ChoiceListedWhenStringNotAllowed) {
  const auto e = ErrorOf(std::string(kMinimal) + "[executive]\ntiming = \"sometimes\"\n");
  EXPECT_NE(std::string(e.what()).find("one of \"timer\""), std::string::npos) << e.what();
}

TEST(Deployment, ActiveControllerMustBeConfigured) {
  const auto e = ErrorOf(R"([rig]
name = "bench"
controller = "lqg"
[controllers.pid]
plugin = "trms_pid"
)");
  EXPECT_EQ(e.key(), "rig.controller");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(std::string(e.what()).find("(pid)"), std::string::npos) << e.what();
}

TEST(Deployment, RigNameMustBeASafeIdentifier) {
  const auto e = ErrorOf(R"([rig]
name = "../etc"
controller = "pid"
[controllers.pid]
plugin = "trms_pid"
)");
  EXPECT_EQ(e.key(), "rig.name");
  EXPECT_EQ(e.line(), 2);
}

TEST(Deployment, MissingRequiredKey) {
  const auto e = ErrorOf("[rig]\nname = \"bench\"\n[controllers.pid]\nplugin = \"x\"\n");
  EXPECT_EQ(e.key(), "rig.controller");
  EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
}

TEST(Deployment, SyntaxErrorHasItsLine) {
  const auto e = ErrorOf("[rig]\nname = \"bench\"\ncontroller = = 3\n");
  EXPECT_EQ(e.line(), 3);
  EXPECT_NE(std::string(e.what()).find("TOML syntax error"), std::string::npos) << e.what();
}

TEST(Deployment, ControllerParamsKeepTheirTypes) {
  const Deployment d = ParseDeployment(std::string(kMinimal) + "[controllers.pid.params]\nkp = 2\nname = \"x\"\non = true\nq = [1, 2.5]\n", "test.toml");
  const auto* c = d.FindController("pid");
  ASSERT_NE(c, nullptr);
  ASSERT_EQ(c->params.size(), 4u);
  EXPECT_EQ(std::get<double>(c->params[0].value), 2.0);
  EXPECT_EQ(std::get<std::string>(c->params[1].value), "x");
  EXPECT_EQ(std::get<bool>(c->params[2].value), true);
  EXPECT_EQ(std::get<std::vector<double>>(c->params[3].value), (std::vector<double>{1.0, 2.5}));
}

TEST(Deployment, UnreadableFileIsAClearError) {
  try {
    (void)rotorlab::config::LoadDeployment("/nonexistent/rig.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/rig.toml"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(Deployment, ScheduleIsSortedAndChecked) {
  const std::string two = std::string(kMinimal) + "[controllers.lqg]\nplugin = \"lqg\"\n";
  const Deployment d = ParseDeployment(two + R"(
[[schedule]]
t_s = 20.0
swap = "lqg"
[[schedule]]
t_s = 10.0
reference = [0.2, -0.1]
ramp_s = 2.0
[[schedule]]
t_s = 30.0
swap = "pid"
)", "test.toml");
  ASSERT_EQ(d.schedule.size(), 3U);
  EXPECT_DOUBLE_EQ(d.schedule[0].t_s, 10.0);
  EXPECT_EQ(d.schedule[0].kind, rotorlab::config::ScheduledAction::Kind::kReference);
  EXPECT_DOUBLE_EQ(d.schedule[0].ramp_s, 2.0);
  EXPECT_EQ(d.schedule[1].controller, "lqg");
  EXPECT_EQ(d.schedule[2].controller, "pid");

  EXPECT_EQ(ErrorOf(two + "[[schedule]]\nt_s = 1\nswap = \"nope\"\n").key(), "schedule[0].swap");
  EXPECT_EQ(ErrorOf(two + "[[schedule]]\nt_s = 1\nswap = \"pid\"\n").key(), "schedule.swap");  // already active
  EXPECT_EQ(ErrorOf(two + "[[schedule]]\nt_s = 1\n").key(), "schedule[0].reference");
  EXPECT_EQ(ErrorOf(two + "[[schedule]]\nt_s = 1\nswap = \"lqg\"\nreference = [0, 0]\n").key(), "schedule[0].swap");
  EXPECT_EQ(ErrorOf(two + "[[schedule]]\nt_s = -1\nswap = \"lqg\"\n").key(), "schedule[0].t_s");
  EXPECT_EQ(ErrorOf(two + "[[schedule]]\nt_s = 1\nswap = \"lqg\"\nwhen = 3\n").key(), "schedule[0].when");

  const std::array<std::string_view, 2> outputs{"az", "el"};
  const std::array<std::string_view, 1> none{"d"};
  const std::array<std::string_view, 2> inputs{"main", "tail"};
  const Deployment bad = ParseDeployment(two + "[[schedule]]\nt_s = 1\nreference = [0.1]\n", "test.toml");
  const auto e = rotorlab::config::testing::ConfigErrorOf([&] { rotorlab::config::CheckAgainstPlant(bad, 6, outputs, none, inputs); }, "a reference of the wrong length");
  EXPECT_EQ(e.key(), "schedule.reference");
}

// Issue 10's keys: the supervisor's limits, command freshness and channels, the audit file, and a
// DDS Security identity found relative to the deployment file (the daemon runs in / under systemd).
TEST(Deployment, SafetyCommandsAuditAndIdentity) {
  const Deployment d = ParseDeployment(std::string(kMinimal) +
                                           "[safety]\nstale_fault_ms = 400\nbudget_strikes = 5\nhang_ms = 50\n"
                                           "[commands]\nmax_age_s = 3\ndds = false\nlocal_socket = \"/run/rotorlab/t.sock\"\n"
                                           "[log]\naudit = \"/var/lib/rotorlab/audit.jsonl\"\n"
                                           "[dds]\nidentity = \"lab/trms-daemon/\"\n",
                                       "/etc/rotorlab/trms.toml");
  EXPECT_DOUBLE_EQ(d.safety.stale_fault_ms, 400.0);
  EXPECT_EQ(d.safety.budget_strikes, 5);
  EXPECT_DOUBLE_EQ(d.safety.hang_ms, 50.0);
  EXPECT_DOUBLE_EQ(d.commands.max_age_s, 3.0);
  EXPECT_FALSE(d.commands.dds);
  EXPECT_EQ(d.commands.local_socket, "/run/rotorlab/t.sock");
  EXPECT_EQ(d.log.audit, "/var/lib/rotorlab/audit.jsonl");
  EXPECT_EQ(d.dds.identity, "/etc/rotorlab/lab/trms-daemon");
  // stale_fault_ms may not be shorter than the sensor timeout that precedes it.
  const auto e = ErrorOf(std::string(kMinimal) + "[executive]\nsensor_timeout_ms = 100\n[safety]\nstale_fault_ms = 50\n");
  EXPECT_NE(std::string(e.what()).find("safety.stale_fault_ms"), std::string::npos) << e.what();
  const Deployment defaults = ParseDeployment(kMinimal, "test.toml");
  EXPECT_DOUBLE_EQ(defaults.safety.stale_fault_ms, 250.0);
  EXPECT_TRUE(defaults.commands.dds);
  EXPECT_TRUE(defaults.dds.identity.empty());
}

// [plugins] dirs: where lab users' own plugins are searched after the shipped directory.
TEST(Deployment, PluginDirsDefaultToTheUsersDirectoryAndAreChecked) {
  EXPECT_EQ(ParseDeployment(kMinimal, "test.toml").plugins.dirs, (std::vector<std::string>{"/var/lib/rotorlab/plugins"}));
  const Deployment d = ParseDeployment(std::string(kMinimal) + "[plugins]\ndirs = [\"/home/lab/plugins\", \"/opt/more\"]\n", "test.toml");
  EXPECT_EQ(d.plugins.dirs, (std::vector<std::string>{"/home/lab/plugins", "/opt/more"}));
  EXPECT_TRUE(ParseDeployment(std::string(kMinimal) + "[plugins]\ndirs = []\n", "test.toml").plugins.dirs.empty());
  const std::string empty = ErrorOf(std::string(kMinimal) + "[plugins]\ndirs = [\"\"]\n").what();
  EXPECT_NE(empty.find("key 'plugins.dirs': expected an array of at most 16 non-empty strings"), std::string::npos) << empty;
  const std::string number = ErrorOf(std::string(kMinimal) + "[plugins]\ndirs = [3]\n").what();
  EXPECT_NE(number.find("key 'plugins.dirs'"), std::string::npos) << number;
}

// [[excitation]] (issue 22): each signal's keys, refused by line and key when they do not fit the
// signal, the rate or the plant, and no two entries on one input at once.
TEST(Deployment, ExcitationEntries) {
  const std::string base = std::string(kMinimal);
  const Deployment d = ParseDeployment(base + R"(
[[excitation]]
channel = "main"
signal = "prbs"
amplitude = 0.1
t = 5
duration_s = 60
band_hz = 2.0
seed = 7

[[excitation]]
channel = "tail"
signal = "chirp"
amplitude = 0.05
duration_s = 30
f0_hz = 0.05
f1_hz = 1.5
open_loop = true
trim = 0.1

[[excitation]]
channel = "main"
signal = "multisine"
amplitude = 0.05
t = 70
duration_s = 50
band_hz = [0.1, 1.0]
)", "test.toml");
  ASSERT_EQ(d.excitation.size(), 3U);
  EXPECT_EQ(d.excitation[0].channel, "main");
  EXPECT_EQ(d.excitation[0].signal.kind, rotorlab::control::ExcitationKind::kPrbs);
  EXPECT_EQ(d.excitation[0].t_s, 5.0);
  EXPECT_EQ(d.excitation[0].signal.band_hi_hz, 2.0);
  EXPECT_EQ(d.excitation[0].signal.seed, 7U);
  EXPECT_FALSE(d.excitation[0].open_loop);
  EXPECT_EQ(d.excitation[1].signal.kind, rotorlab::control::ExcitationKind::kChirp);
  EXPECT_TRUE(d.excitation[1].open_loop);
  EXPECT_EQ(d.excitation[1].trim, 0.1);
  EXPECT_EQ(d.excitation[2].signal.band_lo_hz, 0.1);
  EXPECT_EQ(d.excitation[2].signal.band_hi_hz, 1.0);

  const std::string entry = "\n[[excitation]]\nchannel = \"main\"\namplitude = 0.1\nduration_s = 10\n";
  EXPECT_EQ(ErrorOf(base + entry + "signal = \"noise\"\nband_hz = 1\n").key(), "excitation[0].signal");
  EXPECT_EQ(ErrorOf(base + entry + "signal = \"chirp\"\nband_hz = 1\n").key(), "excitation[0].band_hz");
  EXPECT_EQ(ErrorOf(base + entry + "signal = \"prbs\"\nf1_hz = 1\n").key(), "excitation[0].f1_hz");
  EXPECT_EQ(ErrorOf(base + entry + "signal = \"prbs\"\nband_hz = 1\ntrim = 0.2\n").key(), "excitation[0].trim");
  EXPECT_EQ(ErrorOf(base + entry + "signal = \"prbs\"\nband_hz = [2, 1]\n").key(), "excitation[0].band_hz");
  EXPECT_EQ(ErrorOf(base + entry + "signal = \"prbs\"\n").key(), "excitation[0].band_hz");
  // At 1000 Hz nothing above 500 Hz; the error names the rate.
  const auto nyquist = ErrorOf(base + entry + "signal = \"prbs\"\nband_hz = 600\n");
  EXPECT_EQ(nyquist.key(), "excitation");
  EXPECT_NE(std::string(nyquist.what()).find("executive.rate_hz = 1000"), std::string::npos) << nyquist.what();
  const auto overlap = ErrorOf(base + entry + "signal = \"prbs\"\nband_hz = 1\n" + entry + "signal = \"steps\"\nband_hz = 1\nt = 9\n");
  EXPECT_EQ(overlap.key(), "excitation");
  EXPECT_NE(std::string(overlap.what()).find("overlaps"), std::string::npos) << overlap.what();
  // The channel is the plant's to judge.
  std::string rotor = base + entry + "signal = \"prbs\"\nband_hz = 1\n";
  rotor.replace(rotor.find("channel = \"main\""), 16, "channel = \"rotor\"");
  const Deployment wrong = ParseDeployment(rotor, "test.toml");
  const std::array<std::string_view, 2> outputs{"az", "el"}, inputs{"main", "tail"};
  const std::array<std::string_view, 1> disturbances{"el_torque_nm"};
  const auto channel = rotorlab::config::testing::ConfigErrorOf([&] { rotorlab::config::CheckAgainstPlant(wrong, 6, outputs, disturbances, inputs); }, "channel");
  EXPECT_EQ(channel.key(), "excitation.channel");
  EXPECT_NE(std::string(channel.what()).find("expected an input of trms (main, tail), got \"rotor\""), std::string::npos) << channel.what();
}

// include = [...] (issue 22): an identified [<plant>.nominal] joins the deployment's plant table and
// its hash; a key set twice, another table, or a missing file is refused by file and key.
TEST(Deployment, IncludesSetThePlantsParameters) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("rotorlab-include-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  auto write = [&](const char* name, const std::string& text) { std::ofstream(dir / name) << text; };
  write("identified.toml", "[trms.nominal]\nk_v = 0.0123\nT_mr = 1.15\n");
  write("rig.toml", "include = [\"identified.toml\"]\n" + std::string(kMinimal) + "[trms.nominal]\nk_h = 0.006\n");
  const Deployment d = rotorlab::config::LoadDeployment((dir / "rig.toml").string());
  std::map<std::string, double> nominal;
  for (const auto& s : d.plant.nominal) nominal[s.key] = std::get<double>(s.value);
  EXPECT_EQ(nominal.at("k_v"), 0.0123);
  EXPECT_EQ(nominal.at("T_mr"), 1.15);
  EXPECT_EQ(nominal.at("k_h"), 0.006);
  write("plain.toml", std::string(kMinimal) + "[trms.nominal]\nk_h = 0.006\n");
  EXPECT_NE(d.hash, rotorlab::config::LoadDeployment((dir / "plain.toml").string()).hash);
  write("identified.toml", "[trms.nominal]\nk_v = 0.0124\nT_mr = 1.15\n");
  EXPECT_NE(d.hash, rotorlab::config::LoadDeployment((dir / "rig.toml").string()).hash) << "an included file's bytes count in the hash";

  auto error_of = [&](const std::string& include, const std::string& included, const std::string& tables = "") {
    write("inc.toml", included);
    write("bad.toml", include + kMinimal + tables);
    return rotorlab::config::testing::ConfigErrorOf([&] { (void)rotorlab::config::LoadDeployment((dir / "bad.toml").string()); }, included);
  };
  const auto twice = error_of("include = [\"inc.toml\"]\n", "[trms.nominal]\nk_v = 0.02\n", "[trms.nominal]\nk_v = 0.01\n");
  EXPECT_EQ(twice.key(), "trms.nominal.k_v");
  EXPECT_NE(std::string(twice.what()).find("also set in"), std::string::npos) << twice.what();
  EXPECT_EQ(error_of("include = [\"inc.toml\"]\n", "[rig]\nname = \"x\"\n").key(), "rig");
  EXPECT_EQ(error_of("include = [\"inc.toml\"]\n", "[trms.options]\nmodel = \"TA\"\n").key(), "trms.options");
  EXPECT_EQ(error_of("include = [\"missing.toml\"]\n", "").key(), "include");
  std::filesystem::remove_all(dir);
}
