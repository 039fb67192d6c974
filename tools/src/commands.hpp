#pragma once
// The `rotorlab` verbs. Each returns the process exit code: 0 ok, 1 bad usage, 2 no answer from the
// rig (or a configuration refused), 3 no trim, 4 a command refused by the daemon.

#include <optional>
#include <string>
#include <vector>

#include "dds_client.hpp"
#include "rotorlab/mcap/mcap.hpp"
#include <cstdint>

#include "rotorlab/plants/plant.hpp"

namespace rotorlab::tools {

struct MonitorOptions {
  int count = 0;         ///< stop after N State samples (0: until Ctrl-C)
  bool json = false;     ///< JSON lines instead of the live view
  double seconds = 0.0;  ///< stop after this long (0: no limit)
};

/// `rotorlab plant …`: which plant, built from which settings.
struct PlantOptions {
  std::string plant;
  std::string config_path;        ///< take the plant table from this deployment
  std::vector<std::string> sets;  ///< key=value options; nominal.NAME=… and scale.NAME=… for parameters
  bool json = false;
};

int RunPlantInfo(const PlantOptions& options);
int RunPlantLinearize(const PlantOptions& options, const std::vector<double>& x, const std::vector<double>& u);
/// Exit 3 when the plant has no equilibrium there.
int RunPlantTrim(const PlantOptions& options, std::optional<double> elevation_rad, std::optional<double> altitude_m);

/// One Command to a rig and its reply (`rotorlab timing reset`, later swap/set/stop).
struct CommandOptions {
  protocol::Verb verb = protocol::Verb::kStop;
  std::string target;
  std::vector<double> values;
  double ramp_s = 0.0;
  std::string text;
  bool json = false;
};
/// Exit 0 applied, 2 no answer, 4 refused by the daemon (its code and reason printed).
int RunCommand(const ConnectOptions& connect, const CommandOptions& command);

/// `rotorlab design`: exit 0, 1 unknown controller, 3 no such report.
int RunDesign(const std::string& config_path, const std::string& controller, const std::string& what, bool json);

/// `rotorlab controller new NAME [--dir DIR] [--lang cpp|c] [--plant trms|ce150|quadrotor]`.
struct ControllerNewOptions {
  std::string name, dir, lang = "cpp", plant = "trms";
};
int RunControllerNew(const ControllerNewOptions& options);

/// `rotorlab controller check LIBRARY --config DEPLOYMENT [--params k=v,...] [--json] ...`.
struct ControllerCheckOptions {
  std::string library, config, controller, params, reference, csv;
  double seconds = 20.0;
  bool json = false;
};
int RunControllerCheck(const ControllerCheckOptions& options);

/// `rotorlab experiment SCENARIO --out DIR` (docs/experiments.md): exit 0 done, 1 the run failed or
/// lost samples, 2 the scenario or its deployment refused.
/// Where an experiment runs: the whole stack as processes, or the in-process engine.
enum class Engine : uint8_t { kStack, kInproc };

struct ExperimentOptions {
  std::string scenario;
  Engine engine = Engine::kStack;
  std::string out_dir;
  bool plots = true;
  bool mcap = true;    ///< run.mcap beside data.csv
  bool quiet = false;
  bool check = false;  ///< validate the scenario, derive the deployment, configure its controllers; run nothing
};
int RunExperiment(const ExperimentOptions& options);

/// `rotorlab campaign SPEC --out DIR` (docs/campaigns.md): exit 0 every run ran (some may have
/// failed the criteria: counted in summary.json), 1 a run could not run, 2 the spec refused.
struct CampaignOptions {
  std::string spec;
  std::string out_dir;
  int workers = 0;  ///< 0: one per CPU
  Engine engine = Engine::kInproc;
  bool plots = true;
  bool quiet = false;
  bool slurm = false;  ///< the runs as a Slurm job array (sbatch --wait), gathered here
  int task = -1;       ///< >= 0: one task of that array (its share of the prepared runs), nothing gathered
  int tasks = 0;
};
int RunCampaign(const CampaignOptions& options);

/// `rotorlab replay RECORDING --config DEPLOYMENT --controller NAME` (docs/experiments.md "Replay"):
/// exit 0; 2 bad input (a file, a controller, a recording at another rate).
struct ReplayOptions {
  std::string recording;
  std::string config;
  std::string controller;
  std::string out_dir;  ///< empty: RECORDING's directory/replay-NAME
  bool json = false;
  bool plots = true;
};
int RunReplayCommand(const ReplayOptions& options);

/// `rotorlab identify DATA... --config DEPLOYMENT --params NAME,...` (docs/identification.md): exit 0,
/// 1 the estimation failed (not identifiable, the solver failed), 2 bad input (a file, a name).
struct IdentifyOptions {
  std::vector<std::string> data, validate;
  std::string config;
  std::string params;  ///< comma-separated names of the plant's parameters
  std::string out;     ///< a [<plant>.nominal] table
  std::string plot;    ///< a PNG of measured against simulated outputs
  double segment_s = 2.0;
  double scale_min = 0.2, scale_max = 5.0;
  bool json = false;
  bool quiet = false;
};
int RunIdentify(const IdentifyOptions& options);

/// outputs.png (each output against its reference, and its true value if the file has y_true_*)
/// and inputs.png from a rotorlab CSV (an experiment's data.csv, a `rotorlab record` file), through
/// gnuplot; the script is kept as DIR/plot.gp. `changes`: when the active controller changed, drawn
/// as vertical lines. False (and a message) if the file has no y_*/u_* columns or gnuplot failed.
bool WritePlots(const std::string& csv, const std::string& dir, const std::string& title, const std::vector<std::pair<double, std::string>>& changes);
/// `s` inside a single-quoted gnuplot string (a quote doubled).
std::string GnuplotQuoted(const std::string& s);
/// gnuplot SCRIPT, its output in DIR/plot.out and plot.log; false (said on stderr) if it failed.
bool RunGnuplot(const std::string& script, const std::string& dir);

/// `rotorlab plot FILE [--out DIR]`: exit 0, 1 if it could not plot.
/// `rotorlab plot FILE`: a CSV (record, data.csv) or an MCAP recording (its State table first
/// written as DIR/<name>.csv).
int RunPlot(const std::string& file, const std::string& out_dir);

/// `rotorlab record --out FILE [--format csv|mcap]`: every State sample of the rig to a CSV (header
/// with channel names and units), or to an MCAP file with Status, Event and the command audit as
/// well; a count of lost samples on stderr and in the exit code (0 none lost, 5 some lost, 2 no rig
/// answered). Stops at Ctrl-C, after --seconds or --count.
enum class RecordFormat : uint8_t { kCsv, kMcap };
struct RecordOptions {
  std::string out;
  double seconds = 0.0;
  uint64_t count = 0;
  RecordFormat format = RecordFormat::kCsv;
  mcap::Compression compression = mcap::Compression::kZstd;
};
int RunRecord(const ConnectOptions& connect, const RecordOptions& options);

/// `rotorlab list [--json]`: the rigs answering on the DDS domain within the timeout, with their
/// controller and safety state (from Status). Exit 0, 2 if none answered.
int RunList(const ConnectOptions& connect, bool json);

int RunMonitor(const ConnectOptions& connect, const MonitorOptions& options);

/// `rotorlab events [--json]`: the Event history (keep-last 64), then each new event. Exit 0, 2 if
/// no rig answered within the timeout.
struct EventsOptions {
  bool json = false;
  double seconds = 0.0;  ///< stop after this long (0: until Ctrl-C)
  uint64_t count = 0;    ///< stop after N events
};
int RunEvents(const ConnectOptions& connect, const EventsOptions& options);
/// The documented JSON line of `rotorlab events --json` (docs/monitoring.md).
std::string EventJson(const rotorlab_msg_Event& e);
int RunStatus(const ConnectOptions& connect, bool json);

/// `rotorlab web`: the ground station (docs/monitoring.md). Exit 0 at Ctrl-C/SIGTERM, 1 if it
/// cannot start (port taken, no page, bad token file).
struct WebOptions {
  std::string bind = "127.0.0.1";
  int port = 8080;
  std::string root;                 ///< the page's directory; empty = the build tree's or the installed one
  std::string operator_token_file;  ///< empty: read-only station
  double rate_hz = 50.0;            ///< State to browsers at most this often, per rig
  std::string port_file;            ///< write the port listened on here (for --port 0)
};
int RunWeb(const ConnectOptions& connect, const WebOptions& options);
/// The documented JSON object of `rotorlab status --json` (docs/cli.md), also sent by `rotorlab web`.
std::string StatusJson(const rotorlab_msg_Status& s);

}  // namespace rotorlab::tools
