#pragma once
/// @file
/// What the experiment loader can build, by type name: models ([model] type = "cart_pole"),
/// references ([reference] type = "constant") and controllers ([[controllers]] type = "lqr").
/// The registry holds factories only; the generic types that work on every model ("lqr",
/// "qlpv_nmpc", "dms", ...) are in experiments/builtin (builtinRegistry()), an application's in
/// its own folder (experiments/rover).
/// A factory reads its own keys from its table (ConfigNode), so adding a model or a controller is
/// one add*() call, with no change to the parser:
/// @code
///   auto registry = experiments::builtinRegistry();  // builtin/builtin_types.hpp
///   registry.addController("my_mpc", [](experiments::ConfigNode& table,
///                                       const experiments::ControllerContext& context) {
///     return std::make_unique<MyMpc>(context.model, table.positiveInteger("horizon", 20));
///   });
/// @endcode

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "octane/core/controller.hpp"
#include "octane/core/dynamics.hpp"
#include "octane/core/reference.hpp"
#include "octane/experiments/harness/config.hpp"
#include "octane/experiments/harness/run_attachment.hpp"
#include "octane/experiments/harness/run_metrics.hpp"
#include "octane/experiments/harness/runner.hpp"

namespace octane::experiments {

/// A model built from a config, with the units of its entries (for tables; may be empty).
struct ModelInstance {
  std::unique_ptr<ContinuousDynamics> model;
  std::vector<std::string> state_units;  ///< size nx or empty
  std::vector<std::string> input_units;  ///< size nu or empty
  /// The actuators' saturation, applied by the plant to every input when [plant] saturate_inputs
  /// is on (clips u in place to what the actuators can deliver; must not allocate). Empty when
  /// the model has no limits. The loader sets it to clipping at input_lower/input_upper when the
  /// file declares those.
  std::function<void(VectorRef u)> saturate;
  /// Box limits of the actuators (size nu, +-inf for "none"), from [model] input_lower and
  /// input_upper or set by the factory; empty when the model declares none. The generic
  /// controller types take them as input bounds and the violation metrics as their default.
  Vector input_lower;
  Vector input_upper;
  /// Box limits of the states (size nx, +-inf for "none"; e.g. a URDF's joint position and
  /// velocity limits); empty when the model declares none. The generic NMPC types take them as
  /// state bounds on the predicted states.
  Vector state_lower;
  Vector state_upper;
};

/// What a domain analysis adds to a finished run: metrics (appended to RunMetrics::extra) and the
/// files it wrote into the run's folder.
struct AnalysisResult {
  std::vector<NamedValue> metrics;
  std::vector<std::filesystem::path> files;
};
/// A domain analysis of one run (e.g. an application's physical signals), called after the run
/// with the record and the run's results folder.
using RunAnalysis =
    std::function<AnalysisResult(const RunRecord& record, const std::filesystem::path& run_dir)>;
/// A model type's analysis and the metrics it reports (keys, labels and units; the values are
/// placeholders), so that table columns can be checked before any run.
struct Analysis {
  RunAnalysis run;
  std::vector<NamedValue> metrics;
};

/// What a controller factory may use besides its own table.
struct ControllerContext {
  const ContinuousDynamics& model;
  const ReferenceTrajectory& reference;
  double dt;         ///< the experiment's sample time
  double duration;   ///< the experiment's duration
  std::string name;  ///< the controller's name ([[controllers]] name)
  Vector x_ref0;     ///< reference state at t = 0
  Vector u_ref0;     ///< reference input at t = 0
  /// The model's actuator limits (ModelInstance::input_lower/upper; empty when none).
  Vector input_lower = Vector();
  Vector input_upper = Vector();
  /// The model's state limits (ModelInstance::state_lower/upper; empty when none).
  Vector state_lower = Vector();
  Vector state_upper = Vector();
};

/// What a reference factory may use besides its own table: the model, the experiment's timing and
/// initial state, the model's limits and where the experiment file is (for files it names).
struct ReferenceContext {
  const ContinuousDynamics& model;
  double dt;        ///< the experiment's sample time
  double duration;  ///< the experiment's duration
  Vector x0;        ///< [experiment] x0 when the file gives it, else empty
  /// The model's actuator and state limits (ModelInstance's; empty when none).
  Vector input_lower = Vector();
  Vector input_upper = Vector();
  Vector state_lower = Vector();
  Vector state_upper = Vector();
  /// The folder of the experiment file (relative file names in [reference] are resolved against
  /// it); empty when the experiment did not come from a file.
  std::filesystem::path directory = {};
};

using ModelFactory = std::function<ModelInstance(ConfigNode& table)>;
/// A reference factory that needs only the model (the original form; still accepted).
using ReferenceFactory = std::function<std::unique_ptr<ReferenceTrajectory>(
    ConfigNode& table, const ContinuousDynamics& model)>;
/// A reference factory with the whole ReferenceContext.
using ReferenceContextFactory = std::function<std::unique_ptr<ReferenceTrajectory>(
    ConfigNode& table, const ReferenceContext& context)>;
using ControllerFactory =
    std::function<std::unique_ptr<Controller>(ConfigNode& table, const ControllerContext& context)>;
/// Builds the analysis of runs on a model type, once model and reference exist.
using AnalysisFactory =
    std::function<Analysis(const ContinuousDynamics& model, const ReferenceTrajectory& reference)>;

class ExperimentRegistry {
 public:
  /// An empty registry.
  ExperimentRegistry() = default;

  /// Every model, reference and controller type with its help text, as `octane types` prints it.
  std::string describe() const;
  /// Throws octane::Error if the type is already registered (naming who registered it). `help` lists the type's keys with
  /// their defaults, one per line ("horizon = 20   stages of the prediction"); `octane types`
  /// prints it.
  void addModel(const std::string& type, ModelFactory factory, std::string help = "");
  void addReference(const std::string& type, ReferenceFactory factory, std::string help = "");
  void addReference(const std::string& type, ReferenceContextFactory factory,
                    std::string help = "");
  void addController(const std::string& type, ControllerFactory factory, std::string help = "");
  /// The analysis run after every run on models of `model_type` (at most one per model type).
  void addAnalysis(const std::string& model_type, AnalysisFactory factory);
  /// A top-level table of experiment files read by `factory`, whose attachment joins every run
  /// (e.g. [dump], records/dump.hpp). Without it the table is an unknown key.
  void addAttachment(const std::string& table, AttachmentFactory factory);
  /// Where the types added from now on come from, for `octane types` and the message of a clash:
  /// "" (the default) is the program itself, a plug-in's loader (plugin_loader.hpp) sets its
  /// file ("plug-in /abs/libquadrotor.so") while the plug-in registers.
  void setSource(std::string source) { source_ = std::move(source); }
  const std::string& currentSource() const noexcept { return source_; }
  /// Where a type came from ("" when it is the program's own or unknown); kind is "model",
  /// "reference" or "controller".
  std::string source(const std::string& kind, const std::string& type) const;
  /// The plug-ins loaded into this registry (absolute, canonical paths), in load order.
  const std::vector<std::filesystem::path>& plugins() const noexcept { return plugins_; }
  void addPlugin(const std::filesystem::path& path) { plugins_.push_back(path); }

  /// The registered attachments by table name.
  const std::map<std::string, AttachmentFactory>& attachments() const noexcept {
    return attachments_;
  }

  /// nullptr when the type is unknown.
  const ModelFactory* model(const std::string& type) const;
  /// Every reference factory, whichever form it was registered with.
  const ReferenceContextFactory* reference(const std::string& type) const;
  const ControllerFactory* controller(const std::string& type) const;
  const AnalysisFactory* analysis(const std::string& model_type) const;

  std::vector<std::string> modelTypes() const;
  std::vector<std::string> referenceTypes() const;
  std::vector<std::string> controllerTypes() const;
  /// The help text a type was registered with ("" when none or unknown).
  std::string modelHelp(const std::string& type) const;
  std::string referenceHelp(const std::string& type) const;
  std::string controllerHelp(const std::string& type) const;

 private:
  std::map<std::string, ModelFactory> models_;
  std::map<std::string, ReferenceContextFactory> references_;
  std::map<std::string, ControllerFactory> controllers_;
  std::map<std::string, AnalysisFactory> analyses_;
  std::map<std::string, AttachmentFactory> attachments_;
  std::map<std::string, std::string> model_help_, reference_help_, controller_help_;
  std::map<std::string, std::string> sources_;  ///< "<kind> <type>" -> source
  std::string source_;
  std::vector<std::filesystem::path> plugins_;
};

}  // namespace octane::experiments
