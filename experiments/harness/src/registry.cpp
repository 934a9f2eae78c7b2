#include "octane/experiments/harness/registry.hpp"

#include <sstream>
#include <utility>

#include "octane/core/error.hpp"

namespace octane::experiments {

namespace {

template <class Map>
std::vector<std::string> keysOf(const Map& map) {
  std::vector<std::string> keys;
  for (const auto& [k, v] : map) keys.push_back(k);
  return keys;
}

/// "the program" or "plug-in <file>".
std::string sourceName(const std::string& source) {
  return source.empty() ? std::string("the program (a built-in type)") : source;
}

template <class Map, class Factory>
void addUnique(Map& map, const std::string& kind, const std::string& type, Factory factory,
               std::map<std::string, std::string>& sources, const std::string& source) {
  if (type.empty()) throw Error("experiment registry: empty " + kind + " type name");
  if (!factory) throw Error("experiment registry: empty factory for " + kind + " '" + type + "'");
  std::string key = kind;
  key.append(" ").append(type);
  if (!map.emplace(type, std::move(factory)).second) {
    const auto it = sources.find(key);
    std::string message = "experiment registry: ";
    message.append(kind).append(" type '").append(type).append("' is already registered by ");
    message.append(sourceName(it == sources.end() ? std::string() : it->second));
    throw Error(message);
  }
  sources[key] = source;
}

template <class Map>
const typename Map::mapped_type* lookup(const Map& map, const std::string& type) {
  const auto it = map.find(type);
  return it == map.end() ? nullptr : &it->second;
}

}  // namespace

void ExperimentRegistry::addModel(const std::string& type, ModelFactory factory, std::string help) {
  addUnique(models_, "model", type, std::move(factory), sources_, source_);
  model_help_[type] = std::move(help);
}
void ExperimentRegistry::addReference(const std::string& type, ReferenceFactory factory,
                                      std::string help) {
  if (!factory) throw Error("experiment registry: empty factory for reference '" + type + "'");
  addReference(type,
               ReferenceContextFactory(
                   [f = std::move(factory)](ConfigNode& table, const ReferenceContext& context) {
                     return f(table, context.model);
                   }),
               std::move(help));
}
void ExperimentRegistry::addReference(const std::string& type, ReferenceContextFactory factory,
                                      std::string help) {
  addUnique(references_, "reference", type, std::move(factory), sources_, source_);
  reference_help_[type] = std::move(help);
}
void ExperimentRegistry::addAttachment(const std::string& table, AttachmentFactory factory) {
  addUnique(attachments_, "table", table, std::move(factory), sources_, source_);
}
void ExperimentRegistry::addAnalysis(const std::string& model_type, AnalysisFactory factory) {
  addUnique(analyses_, "analysis", model_type, std::move(factory), sources_, source_);
}

const AnalysisFactory* ExperimentRegistry::analysis(const std::string& model_type) const {
  return lookup(analyses_, model_type);
}

void ExperimentRegistry::addController(const std::string& type, ControllerFactory factory,
                                       std::string help) {
  addUnique(controllers_, "controller", type, std::move(factory), sources_, source_);
  controller_help_[type] = std::move(help);
}

namespace {
std::string helpOf(const std::map<std::string, std::string>& map, const std::string& type) {
  const auto it = map.find(type);
  return it == map.end() ? std::string() : it->second;
}
}  // namespace

std::string ExperimentRegistry::source(const std::string& kind, const std::string& type) const {
  std::string key = kind;
  key.append(" ").append(type);
  return helpOf(sources_, key);
}

std::string ExperimentRegistry::modelHelp(const std::string& type) const {
  return helpOf(model_help_, type);
}
std::string ExperimentRegistry::referenceHelp(const std::string& type) const {
  return helpOf(reference_help_, type);
}
std::string ExperimentRegistry::controllerHelp(const std::string& type) const {
  return helpOf(controller_help_, type);
}

const ModelFactory* ExperimentRegistry::model(const std::string& type) const {
  return lookup(models_, type);
}
const ReferenceContextFactory* ExperimentRegistry::reference(const std::string& type) const {
  return lookup(references_, type);
}
const ControllerFactory* ExperimentRegistry::controller(const std::string& type) const {
  return lookup(controllers_, type);
}

std::vector<std::string> ExperimentRegistry::modelTypes() const { return keysOf(models_); }
std::vector<std::string> ExperimentRegistry::referenceTypes() const { return keysOf(references_); }
std::vector<std::string> ExperimentRegistry::controllerTypes() const {
  return keysOf(controllers_);
}

namespace {

void describeKind(std::ostringstream& out, const char* title, const ExperimentRegistry& registry,
                  const char* kind, const std::vector<std::string>& types,
                  const std::map<std::string, std::string>& help) {
  out << title << " types:\n";
  for (const auto& type : types) {
    const std::string source = registry.source(kind, type);
    out << "  " << type;
    if (!source.empty()) out << "   (from " << source << ")";
    out << "\n";
    std::istringstream lines(helpOf(help, type));
    for (std::string line; std::getline(lines, line);) out << "      " << line << "\n";
  }
  out << "\n";
}

}  // namespace

std::string ExperimentRegistry::describe() const {
  std::ostringstream out;
  describeKind(out, "model ([model] type)", *this, "model", modelTypes(), model_help_);
  describeKind(out, "reference ([reference] type)", *this, "reference", referenceTypes(),
               reference_help_);
  describeKind(out, "controller ([[controllers]] type)", *this, "controller", controllerTypes(),
               controller_help_);
  if (!plugins_.empty()) {
    out << "plug-ins:\n";
    for (const auto& plugin : plugins_) out << "  " << plugin.string() << "\n";
    out << "\n";
  }
  return out.str();
}

}  // namespace octane::experiments
