#include "octane/models/urdf/urdf_robot.hpp"

#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>

#include <console_bridge/console.h>

#include "octane/core/error.hpp"

#ifndef OCTANE_URDF_INSTALLED_ROBOTS
#define OCTANE_URDF_INSTALLED_ROBOTS ""
#endif
#ifndef OCTANE_URDF_SOURCE_ROBOTS
#define OCTANE_URDF_SOURCE_ROBOTS ""
#endif

namespace octane::models::urdf {
namespace {

namespace mb = octane::models::multibody;
constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

std::string named(const std::string& s) { return "'" + s + "'"; }

// urdfdom reports why it refused a file through console_bridge; collect those lines for the
// message instead of letting them go to the terminal. console_bridge's handler is global, so
// parses are serialised.
class CapturingHandler final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

std::mutex& parseMutex() {
  static std::mutex m;
  return m;
}

mb::Transform<double> toTransform(const ::urdf::Pose& pose) {
  mb::Transform<double> t;
  Eigen::Quaterniond q(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z);
  t.R = q.normalized().toRotationMatrix();
  t.p = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return t;
}

const char* typeName(int type) {
  switch (type) {
    case ::urdf::Joint::REVOLUTE:
      return "revolute";
    case ::urdf::Joint::CONTINUOUS:
      return "continuous";
    case ::urdf::Joint::PRISMATIC:
      return "prismatic";
    case ::urdf::Joint::FLOATING:
      return "floating";
    case ::urdf::Joint::PLANAR:
      return "planar";
    case ::urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

bool isMovable(int type) {
  return type == ::urdf::Joint::REVOLUTE || type == ::urdf::Joint::CONTINUOUS ||
         type == ::urdf::Joint::PRISMATIC;
}

// The link's <inertial> as a spatial inertia in the link frame, after checking that it is a real
// body: mass > 0, rotational inertia positive definite and obeying the triangle inequality.
mb::Inertia<double> linkInertia(const std::string& source, const ::urdf::Link& link) {
  const ::urdf::Inertial& in = *link.inertial;
  const std::string where = source + ": link " + named(link.name) + " <inertial>";
  if (!std::isfinite(in.mass) || !(in.mass > 0.0)) {
    throw Error(where + ": <mass value> must be positive and finite, got " + num(in.mass) +
                " (leave <inertial> out for a massless link)");
  }
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!I.allFinite()) throw Error(where + ": <inertia> has a non-finite entry");
  const Eigen::Vector3d l = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
  const double scale = l.cwiseAbs().maxCoeff();
  if (!(l(0) > 1e-12 * scale) || scale == 0.0) {
    throw Error(where + ": <inertia> must be positive definite, its principal moments are " +
                num(l(0)) + ", " + num(l(1)) + ", " + num(l(2)) + " kg m^2");
  }
  if (l(0) + l(1) < l(2) * (1.0 - 1e-9)) {
    throw Error(where + ": <inertia> principal moments " + num(l(0)) + ", " + num(l(1)) + ", " +
                num(l(2)) + " kg m^2 violate the triangle inequality (no real body has them)");
  }
  const mb::Transform<double> X = toTransform(in.origin);
  const Eigen::Matrix3d I_link = X.R * I * X.R.transpose();
  return mb::Inertia<double>::fromCom(in.mass, X.p, I_link);
}

// Top-level elements the tree does not model, and the joints' file order (siblings keep it).
struct XmlFacts {
  std::vector<std::string> transmissions;
  std::map<std::string, int> joint_order;
};

XmlFacts readXml(const std::string& xml, const std::string& source) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) {
    throw Error(source + ":" + std::to_string(doc.ErrorRow()) +
                ": malformed XML: " + doc.ErrorDesc() + " (expected a URDF robot description)");
  }
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Value()) != "robot") {
    throw Error(source + ": expected a <robot> root element, got " +
                (robot == nullptr ? std::string("none") : "<" + std::string(robot->Value()) + ">"));
  }
  XmlFacts facts;
  int order = 0;
  for (const TiXmlElement* e = robot->FirstChildElement(); e != nullptr;
       e = e->NextSiblingElement()) {
    const std::string tag = e->Value();
    const char* name = e->Attribute("name");
    if (tag == "transmission") facts.transmissions.push_back(name != nullptr ? name : "");
    if (tag == "joint" && name != nullptr) facts.joint_order.emplace(name, order++);
  }
  return facts;
}

::urdf::ModelInterfaceSharedPtr parseWithUrdfdom(const std::string& xml,
                                                 const std::string& source) {
  std::lock_guard<std::mutex> lock(parseMutex());
  CapturingHandler handler;
  console_bridge::useOutputHandler(&handler);
  ::urdf::ModelInterfaceSharedPtr model;
  try {
    model = ::urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    console_bridge::restorePreviousOutputHandler();
    throw Error(source + ": not a valid URDF: " + e.what());
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    throw Error(source + ": not a valid URDF" +
                (handler.text().empty() ? std::string() : ": " + handler.text()));
  }
  return model;
}

class TreeBuilder {
 public:
  TreeBuilder(const ::urdf::ModelInterface& model, const std::string& source,
              const UrdfOptions& options, const XmlFacts& facts, UrdfRobot& robot)
      : model_(model),
        source_(source),
        facts_(facts),
        robot_(robot),
        selected_(options.joints.begin(), options.joints.end()) {}

  // Link `link` rides on body `body` (-1: the world) at pose X in that body's frame.
  void visit(const ::urdf::Link& link, int body, const mb::Transform<double>& X) {
    if (link.inertial && body >= 0) {
      robot_.tree.addInertia(body, linkInertia(source_, link).toParent(X));
    } else if (link.inertial) {
      linkInertia(source_, link);  // welded to the world: no dynamics, but still a real body
    }
    if (body >= 0) robot_.tree.addFrame(mb::Frame{link.name, body, X});
    std::vector<::urdf::JointSharedPtr> children = link.child_joints;
    std::stable_sort(children.begin(), children.end(),
                     [&](const auto& a, const auto& b) { return order(a->name) < order(b->name); });
    for (const auto& joint : children) addJoint(*joint, body, X);
  }

 private:
  int order(const std::string& name) const {
    const auto it = facts_.joint_order.find(name);
    return it == facts_.joint_order.end() ? std::numeric_limits<int>::max() : it->second;
  }

  void addJoint(const ::urdf::Joint& j, int body, const mb::Transform<double>& X) {
    const std::string where = source_ + ": joint " + named(j.name);
    if (!isMovable(j.type) && j.type != ::urdf::Joint::FIXED) {
      throw Error(where + " is " + typeName(j.type) +
                  ": not supported (octane's URDF robots have a fixed base and joints of one "
                  "degree of freedom: expected revolute, continuous, prismatic or fixed)");
    }
    if (j.mimic) {
      throw Error(where + " mimics joint " + named(j.mimic->joint_name) +
                  ": <mimic> is not supported (expected independent joints)");
    }
    if (j.dynamics && j.dynamics->friction != 0.0) {
      throw Error(where + ": <dynamics friction> = " + num(j.dynamics->friction) +
                  " is not supported (Coulomb friction is not smooth; expected 0)");
    }
    if (j.dynamics && !(j.dynamics->damping >= 0.0 && std::isfinite(j.dynamics->damping))) {
      throw Error(where + ": <dynamics damping> must be finite and >= 0, got " +
                  num(j.dynamics->damping));
    }
    const mb::Transform<double> X_child = X * toTransform(j.parent_to_joint_origin_transform);
    const ::urdf::Link* child = findChild(j);
    bool moves = false;
    if (isMovable(j.type)) {
      const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
      if (!axis.allFinite() || axis.norm() == 0.0) {
        throw Error(where + ": <axis xyz> is (" + num(axis.x()) + ", " + num(axis.y()) + ", " +
                    num(axis.z()) + "); expected a non-zero direction");
      }
      moves = selected_.empty() || selected_.count(j.name) > 0;
      if (moves) {
        mb::Body b;
        b.name = j.name;
        b.parent = body;
        b.placement = X_child;
        b.joint = j.type == ::urdf::Joint::PRISMATIC ? mb::JointType::kPrismatic
                                                     : mb::JointType::kRevolute;
        b.axis = axis.normalized();
        const int index = robot_.tree.addBody(b);
        robot_.joints.push_back(jointOf(j, where));
        visit(*child, index, mb::Transform<double>::identity());
        return;
      }
    }
    visit(*child, body, X_child);
  }

  const ::urdf::Link* findChild(const ::urdf::Joint& j) const {
    const ::urdf::LinkConstSharedPtr link = model_.getLink(j.child_link_name);
    if (link) return link.get();
    throw Error(source_ + ": joint " + named(j.name) + ": child link " + named(j.child_link_name) +
                " not found");
  }

  UrdfJoint jointOf(const ::urdf::Joint& j, const std::string& where) const {
    UrdfJoint out;
    out.name = j.name;
    out.prismatic = j.type == ::urdf::Joint::PRISMATIC;
    out.lower = -kInf;
    out.upper = kInf;
    out.velocity = kInf;
    out.effort = kInf;
    if (j.limits) {
      const ::urdf::JointLimits& l = *j.limits;
      if (j.type != ::urdf::Joint::CONTINUOUS) {
        if (!std::isfinite(l.lower) || !std::isfinite(l.upper) || l.lower > l.upper) {
          throw Error(where + ": <limit lower upper> = " + num(l.lower) + ", " + num(l.upper) +
                      "; expected finite values with lower <= upper");
        }
        out.lower = l.lower;
        out.upper = l.upper;
      }
      if (!(l.effort >= 0.0) || !(l.velocity >= 0.0)) {
        throw Error(where + ": <limit effort velocity> = " + num(l.effort) + ", " +
                    num(l.velocity) + "; expected values >= 0 (0: no limit)");
      }
      if (l.effort > 0.0) out.effort = l.effort;
      if (l.velocity > 0.0) out.velocity = l.velocity;
    }
    if (j.dynamics) out.damping = j.dynamics->damping;
    return out;
  }

 private:
  const ::urdf::ModelInterface& model_;
  const std::string& source_;
  const XmlFacts& facts_;
  UrdfRobot& robot_;
  std::set<std::string> selected_;
};

}  // namespace

void UrdfOptions::validate() const {
  requireFinite("URDF options gravity", gravity);
  std::set<std::string> seen;
  for (const auto& j : joints) {
    if (j.empty()) throw Error("URDF options joints: empty joint name");
    if (!seen.insert(j).second) {
      throw Error("URDF options joints: joint " + named(j) + " is listed twice");
    }
  }
}

UrdfRobot parseUrdf(const std::string& xml, const std::string& source, const UrdfOptions& options) {
  options.validate();
  const XmlFacts facts = readXml(xml, source);
  if (!facts.transmissions.empty() && !options.ignore_transmissions) {
    throw Error(source + ": transmission " + named(facts.transmissions.front()) +
                " is not supported (joints are driven directly by their inputs; set "
                "ignore_transmissions to load the file without its transmissions)");
  }
  const ::urdf::ModelInterfaceSharedPtr model = parseWithUrdfdom(xml, source);
  for (const auto& name : options.joints) {
    const ::urdf::JointConstSharedPtr j = model->getJoint(name);
    if (!j) {
      std::string names;
      for (const auto& [n, joint] : model->joints_) {
        if (isMovable(joint->type)) names += (names.empty() ? "" : ", ") + n;
      }
      throw Error(source + ": no joint " + named(name) +
                  " (expected one of the file's moving "
                  "joints: " +
                  names + ")");
    }
    if (!isMovable(j->type)) {
      throw Error(source + ": joint " + named(name) + " is " + typeName(j->type) +
                  " and cannot move (expected a revolute, continuous or prismatic joint)");
    }
  }

  UrdfRobot robot{model->getName(), source, mb::KinematicTree(options.gravity), {}};
  TreeBuilder builder(*model, source, options, facts, robot);
  const ::urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw Error(source + ": no root link");
  builder.visit(*root, -1, mb::Transform<double>::identity());

  if (robot.tree.nq() == 0) {
    throw Error(source +
                ": no moving joint (expected at least one revolute, continuous or "
                "prismatic joint)");
  }
  // Every joint must move some mass, or M(q) is singular and qddot undefined.
  mb::TreeData<double> data(robot.tree);
  crba<double>(robot.tree, data, mb::VecX<double>::Zero(robot.tree.nq()));
  const double scale = data.M.diagonal().cwiseAbs().maxCoeff();
  for (int i = 0; i < robot.tree.nq(); ++i) {
    if (!(data.M(i, i) > 1e-12 * scale) || scale == 0.0) {
      throw Error(source + ": joint " + named(robot.joints[static_cast<std::size_t>(i)].name) +
                  " moves no mass (the links it carries have no inertia " +
                  (robot.joints[static_cast<std::size_t>(i)].prismatic ? "along" : "about") +
                  " its axis; expected an <inertial> on them)");
    }
  }
  if (Eigen::LLT<Eigen::MatrixXd>(data.M).info() != Eigen::Success) {
    throw Error(source +
                ": the joint-space mass matrix at q = 0 is not positive definite "
                "(two joints move the same degree of freedom)");
  }
  return robot;
}

UrdfRobot loadUrdf(const std::filesystem::path& file, const UrdfOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw Error("URDF file '" + file.string() + "': not found (expected a robot description file)");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error("URDF file '" + file.string() + "': cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return parseUrdf(ss.str(), file.string(), options);
}

std::filesystem::path findRobotFile(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(file, ec)) return file;
  std::vector<std::filesystem::path> tried{file};
  if (file.is_relative()) {
    for (const char* dir : {OCTANE_URDF_INSTALLED_ROBOTS, OCTANE_URDF_SOURCE_ROBOTS}) {
      if (std::string(dir).empty()) continue;
      const std::filesystem::path candidate = std::filesystem::path(dir) / file;
      if (std::filesystem::is_regular_file(candidate, ec)) return candidate;
      tried.push_back(candidate);
    }
  }
  std::string list;
  for (const auto& p : tried) list += (list.empty() ? "" : ", ") + p.string();
  throw Error("URDF file '" + file.string() + "': not found (looked in: " + list + ")");
}

}  // namespace octane::models::urdf
