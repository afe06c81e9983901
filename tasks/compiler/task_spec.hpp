// The resolved task: what the loader makes of a task file and its templates, and what
// the code generator turns into C++. Every transform is reduced to a chain of
// elementary operations (constant pose, rotation about / translation along a local
// axis by a scalar expression), which is what makes exact Jacobians cheap: each
// coordinate-dependent elementary contributes one twist column.
#pragma once

#include <tasc/spatial.hpp>

#include <string>
#include <vector>

#include "document.hpp"
#include "expression.hpp"

namespace tasc::taskc {

struct Elementary {
  enum class Kind { Constant, Rotation, Translation };
  Kind kind = Kind::Constant;
  int axis = 0;           // 0 = x, 1 = y, 2 = z (Rotation, Translation)
  ExprPtr amount;         // angle or distance (Rotation, Translation)
  Pose<double> constant;  // Constant
  std::string origin;     // what it came from, for generated comments
};
using Chain = std::vector<Elementary>;

/// Folds constant elementaries into single constant poses and drops identities.
Chain normalize(const Chain& chain);
/// inv(E1 E2 ... En) = inv(En) ... inv(E1) with inv(Rot(e)) = Rot(-e), inv(Trans(e)) = Trans(-e).
Chain inverse(const Chain& chain);

struct CoordinateGroup {
  std::string name;
  VarKind kind;
  int offset = 0;
  std::vector<std::string> entries;  // short names; full name is "<group>.<entry>"
  SourceLocation where;
  int size() const { return static_cast<int>(entries.size()); }
};

struct Coordinate {
  std::string name;  // full name
  int group = 0;     // index into the groups of its kind
  double nominal = 0;
  double min = -1e3, max = 1e3;  // the declared range, else tasc::kDefaultCoordinateSpan
};

struct Parameter {
  std::string name;
  double value = 0;
  bool tunable = false;
  int index = -1;  // into the tunable-parameter vector when tunable
  std::string unit;
  double min = -1e300, max = 1e300;
  SourceLocation where;
};

struct Frame {
  enum class Kind { World, Object, Handle };
  std::string name;
  Kind kind = Kind::World;
  int parent = -1;  // frame index; -1 for world
  Chain pose_in_parent;
  SourceLocation where;
};

struct Joint {
  std::string name;
  int from = -1, to = -1;  // frames; `pose` is the pose of `to` in `from`
  Chain pose;
  SourceLocation where;
};

struct Loop {
  std::string name;
  std::vector<std::string> items;
  std::vector<std::string> steps;  // human-readable expansion, one per hop
  Chain chain;                     // the whole loop product, normalized
  int feature_group = -1;
  int row = 0;  // first row in l
  SourceLocation where;
};

/// Where a measurement model holds (the camera sees the point, the foot touches, the
/// beam hits): each bound is min <= expr <= max. Outside it the sensor reads "not valid".
struct DomainBound {
  ExprPtr expr;
  std::string text;
  double min = -1e300, max = 1e300;
};

struct OutputEquation {
  std::string name;
  ExprPtr expr;
  std::string text;
  std::vector<DomainBound> domain;
  double tolerance = 1e-3;  // |y - y_d| that counts as converged (tasc run, tests)
  std::string unit;
  SourceLocation where;
};

struct DifferentialDrive {
  bool present = false;
  int x = -1, y = -1, psi = -1;  // robot-coordinate indices
  std::string radius, track;     // parameter names
  SourceLocation where;
};

struct TaskSpec {
  std::string name;
  std::string description;
  std::string source_file;
  std::vector<std::string> dependencies;  // every file read, for the build's depfile

  std::vector<CoordinateGroup> groups[3];  // by VarKind Robot, Feature, Uncertainty
  std::vector<Coordinate> coords[3];
  std::vector<Parameter> parameters;
  int tunable_count = 0;

  std::vector<Frame> frames;  // frames[0] is world
  std::vector<Joint> joints;
  std::vector<Loop> loops;  // ordered by their feature group
  std::vector<OutputEquation> outputs, measurements;
  DifferentialDrive drive;

  int size(VarKind k) const { return static_cast<int>(coords[static_cast<int>(k)].size()); }
  /// "q[3] arm.q4" style names for generated comments.
  std::string var_name(Var v) const;
};

/// Loads, instantiates templates, resolves and validates a task file.
/// Throws TaskError naming file, line and the problem.
TaskSpec load_task(const std::string& path);

}  // namespace tasc::taskc
