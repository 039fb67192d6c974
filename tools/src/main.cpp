// rotorlab: the command-line DDS client of rotorlabd, and the plant model tools. See docs/cli.md.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "commands.hpp"
#include "rotorlab/config/deployment.hpp"
#include "rotorlab/config/error.hpp"

namespace {

// An option whose words name the values of an enum (a closed set): CLI11's own transformer prints
// the enum's byte in its error message, which truncated it ("Check xml value in {csv->"). This one
// refuses with the words: "--format: xml is not one of csv, mcap".
template <typename E>
CLI::Option* AddChoice(CLI::App* sub, const std::string& name, E& target, const std::map<std::string, E>& words, const std::string& help) {
  std::string list;
  for (const auto& [word, value] : words) list += (list.empty() ? "" : "|") + word;
  return sub->add_option_function<std::string>(name, [&target, words](const std::string& word) { target = words.at(word); }, help)
      ->check(CLI::Validator(
          [words, list](std::string& word) {
            return words.count(word) != 0 ? std::string() : word + " is not one of " + list;
          },
          list))
      ->option_text(list);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotorlab - watch and command rotorlab rigs over DDS"};
  app.require_subcommand(1);
  rotorlab::tools::ConnectOptions connect;
  auto add_connect = [&connect](CLI::App* sub) {
    sub->add_option("-c,--config", connect.config_path, "deployment file (rig name, DDS domain, loopback)");
    sub->add_option("--domain", connect.domain, "DDS domain id")->check(CLI::Range(0, 230));
    sub->add_flag("--loopback", connect.loopback, "loopback-only DDS (interface lo, peer 127.0.0.1)");
    sub->add_option("--rig", connect.rig, "only this rig");
    sub->add_option("--timeout", connect.timeout_s, "seconds to wait for the rig to answer")->check(CLI::PositiveNumber);
    sub->add_option("--identity", connect.identity, "DDS Security identity directory from scripts/lab-ca.sh (or ROTORLAB_IDENTITY)");
    sub->add_option("--socket", connect.socket, "commands: the daemon's local command socket (commands.local_socket) instead of DDS");
  };

  rotorlab::tools::MonitorOptions monitor;
  auto* mon = app.add_subcommand("monitor", "live view of a rig's outputs, references and inputs");
  add_connect(mon);
  mon->add_option("--count", monitor.count, "exit after N State samples")->check(CLI::NonNegativeNumber);
  mon->add_flag("--json", monitor.json, "print State samples as JSON lines");
  mon->add_option("--seconds", monitor.seconds, "exit after this many seconds")->check(CLI::NonNegativeNumber);

  rotorlab::tools::RecordOptions record;
  auto* rec = app.add_subcommand("record", "every State sample of a rig to a CSV file, or to MCAP with Status, Event and the command audit; a count of any lost");
  add_connect(rec);
  rec->add_option("--out", record.out, "CSV file (written as samples arrive) or MCAP file (--format mcap)")->required();
  const std::map<std::string, rotorlab::tools::RecordFormat> kFormats{{"csv", rotorlab::tools::RecordFormat::kCsv}, {"mcap", rotorlab::tools::RecordFormat::kMcap}};
  AddChoice(rec, "--format", record.format, kFormats, "csv (default) or mcap");
  const std::map<std::string, rotorlab::mcap::Compression> kCompressions{
      {"zstd", rotorlab::mcap::Compression::kZstd}, {"lz4", rotorlab::mcap::Compression::kLz4}, {"none", rotorlab::mcap::Compression::kNone}};
  AddChoice(rec, "--compression", record.compression, kCompressions, "MCAP chunks: zstd (default), lz4 or none");
  rec->add_option("--seconds", record.seconds, "stop after this many seconds")->check(CLI::NonNegativeNumber);
  rec->add_option("--count", record.count, "stop after N samples")->check(CLI::NonNegativeNumber);

  std::string plot_csv, plot_out;
  auto* plot = app.add_subcommand("plot", "PNG plots of a recording: outputs against references, and inputs");
  plot->add_option("file", plot_csv, "a rotorlab record file (CSV or MCAP), an experiment's data.csv or run.mcap")->required();
  plot->add_option("--out", plot_out, "directory for outputs.png, inputs.png, plot.gp (default: the file's)");

  bool list_json = false;
  auto* list = app.add_subcommand("list", "the rigs on the DDS domain, with their controller and safety state");
  add_connect(list);
  list->add_flag("--json", list_json, "print as a JSON array");

  rotorlab::tools::EventsOptions events;
  auto* ev = app.add_subcommand("events", "the rig's event log: the recent history, then each event as it happens");
  add_connect(ev);
  ev->add_flag("--json", events.json, "print events as JSON lines");
  ev->add_option("--seconds", events.seconds, "exit after this many seconds")->check(CLI::NonNegativeNumber);
  ev->add_option("--count", events.count, "exit after N events")->check(CLI::NonNegativeNumber);

  rotorlab::tools::WebOptions web;
  auto* web_cmd = app.add_subcommand("web", "the web ground station: live plots, status, events and controls in a browser");
  add_connect(web_cmd);
  web_cmd->add_option("--port", web.port, "TCP port (0: any free one)")->check(CLI::Range(0, 65535));
  web_cmd->add_option("--bind", web.bind, "IPv4 address to listen on (0.0.0.0: every interface)");
  web_cmd->add_option("--root", web.root, "the page's directory (default: the installed one)");
  web_cmd->add_option("--operator-token-file", web.operator_token_file, "a file holding the operator token (without it: read-only)");
  web_cmd->add_option("--rate", web.rate_hz, "State samples per second to each browser, per rig")->check(CLI::Range(1.0, 1000.0));
  web_cmd->add_option("--port-file", web.port_file, "write the port listened on to this file");

  bool status_json = false;
  auto* status = app.add_subcommand("status", "print the rig's Status once");
  add_connect(status);
  status->add_flag("--json", status_json, "print as JSON");

  rotorlab::tools::CommandOptions timing_reset;
  timing_reset.verb = rotorlab::protocol::Verb::kTimingReset;
  auto* timing = app.add_subcommand("timing", "the executive's timing statistics");
  timing->require_subcommand(1);
  auto* timing_reset_cmd = timing->add_subcommand("reset", "clear the timing histograms at the next cycle boundary");
  add_connect(timing_reset_cmd);
  timing_reset_cmd->add_flag("--json", timing_reset.json, "print the reply as JSON");

  // Commands to the rig (docs/cli.md): each prints the daemon's answer and exits 4 when refused.
  rotorlab::tools::CommandOptions cmd;
  bool cmd_json = false;
  auto add_command = [&](CLI::App* sub) {
    add_connect(sub);
    sub->add_flag("--json", cmd_json, "print the reply as JSON");
  };
  double shadow_cycles = 0.0;
  auto* swap = app.add_subcommand("swap", "make another configured controller active (bumpless, with automatic rollback)");
  add_command(swap);
  swap->add_option("controller", cmd.target, "a [controllers.NAME] of the deployment")->required();
  swap->add_option("--shadow", shadow_cycles, "first run it in shadow for this many cycles")->check(CLI::NonNegativeNumber);
  auto* shadow = app.add_subcommand("shadow", "run a configured controller in shadow and report how far its output is from the active one");
  add_command(shadow);
  shadow->add_option("controller", cmd.target, "a [controllers.NAME] of the deployment")->required();
  double shadow_only = 1000.0;
  shadow->add_option("--cycles", shadow_only, "how many cycles (default 1000)")->check(CLI::PositiveNumber);
  auto* set = app.add_subcommand("set", "set a value on the rig");
  set->require_subcommand(1);
  auto* set_ref = set->add_subcommand("reference", "the reference, one value per output (a step, or a ramp with --ramp)");
  add_command(set_ref);
  set_ref->add_option("values", cmd.values, "comma-separated, e.g. 0.2,0.3")->required()->delimiter(',');
  set_ref->add_option("--ramp", cmd.ramp_s, "ramp to it over this many seconds")->check(CLI::NonNegativeNumber);
  std::vector<std::string> param_sets;
  bool param_rollback = false;
  auto* params = app.add_subcommand("params", "show a controller's parameters, or change them live (--set), or roll back");
  add_command(params);
  params->add_option("controller", cmd.target, "default: the active controller");
  params->add_option("--set", param_sets, "key=value; repeatable; applied together at one cycle boundary");
  params->add_flag("--rollback", param_rollback, "restore the previous parameter version");
  std::string excite_file;
  bool excite_cancel = false;
  auto* excite = app.add_subcommand("excite", "apply [[excitation]] entries from a file to the running rig (docs/identification.md)");
  add_command(excite);
  excite->add_option("file", excite_file, "TOML with [[excitation]] tables; t counts from when the rig applies them");
  excite->add_flag("--cancel", excite_cancel, "stop any excitation now (also the deployment's)");
  auto* reset = app.add_subcommand("reset", "clear latched faults; the controller restarts bumplessly");
  add_command(reset);
  auto* stop = app.add_subcommand("stop", "stop the daemon; the rig goes to its safe output");
  add_command(stop);

  // System identification from recorded runs: no rig, no DDS.
  rotorlab::tools::IdentifyOptions identify;
  std::string identify_bounds;
  auto* identify_cmd = app.add_subcommand("identify", "estimate plant parameters from recorded runs (output error, multiple shooting, Ceres)");
  identify_cmd->add_option("data", identify.data, "recordings to estimate from: experiment data.csv or `rotorlab record` CSV")->required();
  identify_cmd->add_option("-c,--config", identify.config, "the deployment whose plant and values to start from")->required();
  identify_cmd->add_option("--params", identify.params, "parameters to estimate, comma-separated (names of `rotorlab plant info`)")->required();
  identify_cmd->add_option("--validate", identify.validate, "held-out recordings: the fit without re-estimating the parameters");
  identify_cmd->add_option("--out", identify.out, "write the estimates as a [<plant>.nominal] table (TOML) a deployment includes");
  identify_cmd->add_option("--plot", identify.plot, "write a PNG of measured against simulated outputs");
  identify_cmd->add_option("--segment-s", identify.segment_s, "multiple shooting: segment length [s] (default 2)");
  identify_cmd->add_option("--scale-bounds", identify_bounds, "LO,HI: each estimate within LO..HI times the deployment's value (default 0.2,5)");
  identify_cmd->add_flag("--json", identify.json, "print the result as JSON");
  identify_cmd->add_flag("-q,--quiet", identify.quiet, "no progress lines");

  // Controller design reports: no rig, no DDS.
  std::string design_config, design_controller, design_what = "design";
  bool design_json = false;
  auto* design = app.add_subcommand("design", "what a configured controller synthesizes at configure time (gains, estimator, poles)");
  design->add_option("config", design_config, "deployment file")->required();
  design->add_option("--controller", design_controller, "a [controllers.NAME] of the deployment")->required();
  design->add_flag("--json", design_json, "print only the JSON report");
  design->add_option("--report", design_what, "which report (default: design)");
  bool design_surface = false;
  design->add_flag("--surface", design_surface, "the normalized control surface (fuzzy controllers): --report surface");

  // Controllers of one's own (docs/sdk.md): a scaffold, and the offline preflight.
  auto* controller_cmd = app.add_subcommand("controller", "your own controllers: scaffold a project, check a plugin before it drives a rig");
  controller_cmd->require_subcommand(1);
  rotorlab::tools::ControllerNewOptions controller_new;
  auto* controller_new_cmd = controller_cmd->add_subcommand("new", "scaffold an out-of-tree controller project that builds against the installed SDK");
  controller_new_cmd->add_option("name", controller_new.name, "the controller's name: [a-z][a-z0-9_]*")->required();
  controller_new_cmd->add_option("--dir", controller_new.dir, "where to create NAME/ (default: here)");
  controller_new_cmd->add_option("--lang", controller_new.lang, "cpp (default) or c")->check(CLI::IsMember({"cpp", "c"}));
  controller_new_cmd->add_option("--plant", controller_new.plant, "trms (default), ce150 or quadrotor")->check(CLI::IsMember({"trms", "ce150", "quadrotor"}));
  rotorlab::tools::ControllerCheckOptions controller_check;
  auto* controller_check_cmd = controller_cmd->add_subcommand("check", "offline preflight of a plugin file: ABI, schema, closed loop on the plant model, RT path, linear certificate");
  controller_check_cmd->add_option("library", controller_check.library, "the plugin file (.so)")->required();
  controller_check_cmd->add_option("-c,--config", controller_check.config, "the deployment whose rig and plant the check uses")->required();
  controller_check_cmd->add_option("--controller", controller_check.controller, "start from the parameters of this [controllers.NAME] of the deployment");
  controller_check_cmd->add_option("--params", controller_check.params, "the controller's parameters: k=v,k=v (arrays as [a,b]), over --controller's");
  controller_check_cmd->add_option("--seconds", controller_check.seconds, "closed-loop duration [s] (default 20)")->check(CLI::Range(0.01, 3600.0));
  controller_check_cmd->add_option("--reference", controller_check.reference, "the step's reference a,b,... (default: the deployment's)");
  controller_check_cmd->add_option("--csv", controller_check.csv, "write the closed loop to a CSV file (rotorlab plot reads it)");
  controller_check_cmd->add_flag("--json", controller_check.json, "print the report as JSON");

  // Experiments: the whole stack in lockstep, started and stopped by this process.
  // --engine of `experiment` and `campaign`.
  const std::map<std::string, rotorlab::tools::Engine> kEngines{{"stack", rotorlab::tools::Engine::kStack}, {"inproc", rotorlab::tools::Engine::kInproc}};
  rotorlab::tools::ExperimentOptions experiment;
  bool no_plots = false;
  auto* exp = app.add_subcommand("experiment", "run a scenario in lockstep (the whole stack, or --engine inproc); write data.csv, metrics.json and plots");
  exp->add_option("scenario", experiment.scenario, "scenario file (docs/experiments.md)")->required();
  exp->add_option("--out", experiment.out_dir, "output directory (created)")->required();
  exp->add_flag("--no-plots", no_plots, "skip the PNG plots");
  bool no_mcap = false;
  exp->add_flag("--no-mcap", no_mcap, "skip run.mcap");
  exp->add_flag("-q,--quiet", experiment.quiet, "no progress bar");
  exp->add_flag("--check", experiment.check, "validate the scenario and configure its controllers; start nothing");
  AddChoice(exp, "--engine", experiment.engine, kEngines, "stack (default): RouDi, rotorlabd, rotorlab-sim; inproc: the same simulator and control loop in this process");

  // Campaigns: one scenario many times, each run with its own draw (docs/campaigns.md).
  rotorlab::tools::CampaignOptions campaign;
  bool campaign_no_plots = false;
  auto* campaign_cmd = app.add_subcommand("campaign", "run a scenario many times with drawn parameters and noise; write runs.csv, summary.json and plots");
  campaign_cmd->add_option("spec", campaign.spec, "campaign file (docs/campaigns.md)")->required();
  campaign_cmd->add_option("--out", campaign.out_dir, "output directory (created)")->required();
  campaign_cmd->add_option("--workers", campaign.workers, "runs at a time (default: one per CPU)")->check(CLI::PositiveNumber);
  AddChoice(campaign_cmd, "--engine", campaign.engine, kEngines, "inproc (default): each run in one process; stack: RouDi, rotorlabd, rotorlab-sim");
  campaign_cmd->add_flag("--no-plots", campaign_no_plots, "skip the PNG plots");
  campaign_cmd->add_flag("-q,--quiet", campaign.quiet, "no progress bar");
  campaign_cmd->add_flag("--slurm", campaign.slurm, "run as a Slurm job array (sbatch; --workers tasks, default 16), then gather here");
  auto* task_opt = campaign_cmd->add_option("--task", campaign.task, "(a Slurm array task's) run the prepared runs K, K + N, ... and gather nothing")
                       ->check(CLI::NonNegativeNumber);
  campaign_cmd->add_option("--tasks", campaign.tasks, "(with --task) N, the array's size")->check(CLI::PositiveNumber)->needs(task_opt);
  task_opt->needs("--tasks");
  task_opt->excludes("--slurm");

  // Replay: a recorded run through another controller, open loop, in process.
  rotorlab::tools::ReplayOptions replay;
  bool replay_no_plots = false;
  auto* replay_cmd = app.add_subcommand("replay", "feed a recorded run's measurements and references through another controller; what it would have commanded");
  replay_cmd->add_option("recording", replay.recording, "an experiment's data.csv or a `rotorlab record` CSV (every cycle)")->required();
  replay_cmd->add_option("-c,--config", replay.config, "the deployment whose controller to replay")->required();
  replay_cmd->add_option("--controller", replay.controller, "a controller of the deployment ([controllers.NAME])")->required();
  replay_cmd->add_option("--out", replay.out_dir, "output directory (default: the recording's directory/replay-NAME)");
  replay_cmd->add_flag("--json", replay.json, "the differences as one JSON object");
  replay_cmd->add_flag("--no-plots", replay_no_plots, "skip replay.png");

  // Model tools: no rig, no DDS.
  rotorlab::tools::PlantOptions plant;
  auto* plant_cmd = app.add_subcommand("plant", "the plant models: info, linearize, trim");
  plant_cmd->require_subcommand(1);
  auto add_plant = [&plant](CLI::App* sub) {
    sub->add_option("plant", plant.plant, "trms | ce150 | quadrotor")->required();
    sub->add_option("-c,--config", plant.config_path, "take the plant table (options, nominal, scale) from this deployment");
    sub->add_option("--set", plant.sets, "option key=value (e.g. model=TA), or nominal.NAME=value / scale.NAME=factor; repeatable");
    sub->add_flag("--json", plant.json, "print as JSON");
  };
  auto* plant_info = plant_cmd->add_subcommand("info", "states, inputs, outputs, limits and parameter values");
  add_plant(plant_info);
  std::vector<double> lin_x, lin_u;
  auto* plant_lin = plant_cmd->add_subcommand("linearize", "A, B, C, D at (x, u) by central differences");
  add_plant(plant_lin);
  plant_lin->add_option("--x", lin_x, "state, comma-separated (default: zeros)")->delimiter(',');
  plant_lin->add_option("--u", lin_u, "input, comma-separated (default: zeros)")->delimiter(',');
  std::optional<double> trim_elevation, trim_altitude;
  auto* plant_trim = plant_cmd->add_subcommand("trim", "an equilibrium (x*, u*): TRMS hover, CE-150 eq. 2.14, quadrotor hover");
  add_plant(plant_trim);
  plant_trim->add_option("--elevation", trim_elevation, "elevation [rad] (trms, ce150)");
  plant_trim->add_option("--altitude", trim_altitude, "altitude [m] (quadrotor)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (mon->parsed()) return rotorlab::tools::RunMonitor(connect, monitor);
    if (rec->parsed()) return rotorlab::tools::RunRecord(connect, record);
    if (plot->parsed()) return rotorlab::tools::RunPlot(plot_csv, plot_out);
    if (list->parsed()) return rotorlab::tools::RunList(connect, list_json);
    if (status->parsed()) return rotorlab::tools::RunStatus(connect, status_json);
    if (ev->parsed()) return rotorlab::tools::RunEvents(connect, events);
    if (web_cmd->parsed()) return rotorlab::tools::RunWeb(connect, web);
    if (timing_reset_cmd->parsed()) return rotorlab::tools::RunCommand(connect, timing_reset);
    cmd.json = cmd_json;
    if (swap->parsed()) {
      cmd.verb = rotorlab::protocol::Verb::kSwap;
      if (shadow_cycles > 0) cmd.values = {shadow_cycles};
      return rotorlab::tools::RunCommand(connect, cmd);
    }
    if (shadow->parsed()) {
      cmd.verb = rotorlab::protocol::Verb::kShadow;
      cmd.values = {shadow_only};
      return rotorlab::tools::RunCommand(connect, cmd);
    }
    if (set_ref->parsed()) {
      cmd.verb = rotorlab::protocol::Verb::kReference;
      return rotorlab::tools::RunCommand(connect, cmd);
    }
    if (params->parsed()) {
      cmd.verb = param_rollback ? rotorlab::protocol::Verb::kParamsRollback : rotorlab::protocol::Verb::kParams;
      for (const auto& kv : param_sets) cmd.text += kv + "\n";
      return rotorlab::tools::RunCommand(connect, cmd);
    }
    if (reset->parsed()) {
      cmd.verb = rotorlab::protocol::Verb::kReset;
      return rotorlab::tools::RunCommand(connect, cmd);
    }
    if (stop->parsed()) {
      cmd.verb = rotorlab::protocol::Verb::kStop;
      return rotorlab::tools::RunCommand(connect, cmd);
    }
    if (excite->parsed()) {
      if (excite_cancel == !excite_file.empty()) {
        std::fprintf(stderr, "rotorlab excite: give a FILE of [[excitation]] entries, or --cancel\n");
        return 2;
      }
      cmd.verb = rotorlab::protocol::Verb::kExcite;
      if (!excite_cancel) {
        std::ifstream in(excite_file);
        if (!in) {
          std::fprintf(stderr, "rotorlab excite: cannot read %s\n", excite_file.c_str());
          return 2;
        }
        std::stringstream text;
        text << in.rdbuf();
        // Checked here by the file's lines (any rate: the rig checks its own), sent compact.
        cmd.text = rotorlab::config::ExcitationText(rotorlab::config::ParseExcitation(text.str(), excite_file, 1e9));
        if (cmd.text.empty()) {
          std::fprintf(stderr, "rotorlab excite: %s has no [[excitation]] entry (--cancel stops an excitation)\n", excite_file.c_str());
          return 2;
        }
      }
      return rotorlab::tools::RunCommand(connect, cmd);
    }
    if (exp->parsed()) {
      experiment.plots = !no_plots;
      experiment.mcap = !no_mcap;
      return rotorlab::tools::RunExperiment(experiment);
    }
    if (controller_new_cmd->parsed()) return rotorlab::tools::RunControllerNew(controller_new);
    if (controller_check_cmd->parsed()) return rotorlab::tools::RunControllerCheck(controller_check);
    if (identify_cmd->parsed()) {
      if (!identify_bounds.empty()) {
        const auto comma = identify_bounds.find(',');
        try {
          if (comma == std::string::npos) throw std::invalid_argument("no comma");
          identify.scale_min = std::stod(identify_bounds.substr(0, comma));
          identify.scale_max = std::stod(identify_bounds.substr(comma + 1));
        } catch (const std::exception&) {
          std::fprintf(stderr, "rotorlab identify: --scale-bounds: expected LO,HI (e.g. 0.5,2), got \"%s\"\n", identify_bounds.c_str());
          return 2;
        }
      }
      return rotorlab::tools::RunIdentify(identify);
    }
    if (replay_cmd->parsed()) {
      replay.plots = !replay_no_plots;
      return rotorlab::tools::RunReplayCommand(replay);
    }
    if (campaign_cmd->parsed()) {
      campaign.plots = !campaign_no_plots;
      return rotorlab::tools::RunCampaign(campaign);
    }
    if (design->parsed()) return rotorlab::tools::RunDesign(design_config, design_controller, design_surface ? "surface" : design_what, design_json);
    if (plant_info->parsed()) return rotorlab::tools::RunPlantInfo(plant);
    if (plant_lin->parsed()) return rotorlab::tools::RunPlantLinearize(plant, lin_x, lin_u);
    if (plant_trim->parsed()) return rotorlab::tools::RunPlantTrim(plant, trim_elevation, trim_altitude);
  } catch (const rotorlab::config::ConfigError& e) {
    std::fprintf(stderr, "rotorlab: configuration refused: %s\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "rotorlab: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rotorlab: %s\n", e.what());
    return 1;
  }
  return 1;
}
