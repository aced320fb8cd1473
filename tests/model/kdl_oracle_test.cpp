// KDL 1.5 (via kdl_parser) as an oracle for our kinematics and mass properties.
//
// KDL has a fixed base: its poses and Jacobians are relative to the dummy root, which coincides
// with root_link. We compose them with the base pose of q (built with KDL's own quaternion
// conversion). TreeJntToJacSolver returns, per joint column, the twist of the segment expressed
// in the ROOT frame with its reference point at the segment's origin (it moves each column's
// reference point to the segment tip, then changes the base to the root), i.e. (linear velocity of
// the frame origin, angular velocity) in root coordinates, linear first. Our mixed J_WF's joint
// columns are the same twist in world coordinates: J_WF[:, 6 + j] = diag(R_WB, R_WB) J_kdl[:,
// q_nr(j)]. The base columns are checked against the rigid-body form [I, -[p_WF - p_WB]x; 0, I].
//
// With the full reference URDF (locked joints at the generator's lock values), the same checks
// validate the generator's lumping of transforms and, through the sum of KDL's segment inertias,
// of masses, centres of mass and rotational inertias.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>
#include <kdl/jacobian.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treejnttojacsolver.hpp>

#include "model/centroidal.hpp"
#include "model/jacobian.hpp"
#include "model/kinematics.hpp"
#include "tests/tools/oracle_models.hpp"
#include "tests/tools/random_state.hpp"

namespace icub::model {
namespace {

using testing::KdlModel;
using testing::RandomState;

constexpr int kSamples = 1000;
constexpr double kTol = 1e-10;

// Largest error over the samples, with where it happened, for the failure message and the log.
struct Worst {
  double error = 0.0;
  int sample = -1;
  std::string where;
  void update(double e, int i, const std::string& w) {
    if (e > error || sample < 0) {
      error = e;
      sample = i;
      where = w;
    }
  }
};

void report(const char* test, const char* quantity, const Worst& w) {
  std::printf("[ oracle   ] %s: max |error| of %s = %.3g (sample %d, %s), tolerance %.0e\n", test,
              quantity, w.error, w.sample, w.where.c_str(), kTol);
}

ConfigVector with_identity_base(ConfigVector q) {
  q.head<3>().setZero();
  q.segment<4>(3) << 0.0, 0.0, 0.0, 1.0;
  return q;
}

Mat3 skew3(const Vec3& a) {
  Mat3 S;
  S << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return S;
}

bool has_reference() { return std::filesystem::exists(testing::reference_urdf_path()); }

std::string no_reference_message() {
  return "no reference URDF at " + testing::reference_urdf_path() +
         " (set ICUB_REFERENCE_DIR to the folder holding the public iCub model.urdf)";
}

const KdlModel& reduced_kdl() {
  static const KdlModel kdl = testing::load_kdl_model(testing::reduced_urdf_path());
  return kdl;
}

const KdlModel& reference_kdl() {
  static const KdlModel kdl = testing::load_kdl_model(testing::reference_urdf_path());
  return kdl;
}

// Frame poses: ours against KDL's root-relative pose composed with the base pose of q.
void check_frame_poses(const KdlModel& kdl, std::uint64_t seed, const char* test) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(seed);
  KDL::TreeFkSolverPos_recursive fk(kdl.tree);
  std::array<Worst, kNumFrames> worst{};
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q = rs.configuration();
    forward_kinematics(m, d, q);
    const KDL::JntArray qk = testing::kdl_joint_positions(kdl, q.tail<kNumJoints>());
    const KDL::Frame X_WB = testing::base_pose(q);
    for (int f = 0; f < kNumFrames; ++f) {
      KDL::Frame X_BF;
      ASSERT_GE(fk.JntToCart(qk, X_BF, std::string(kFrameNames[f])), 0) << kFrameNames[f];
      const KDL::Frame X_WF = X_WB * X_BF;
      const Se3& ours = d.X_WF[f];
      const double e = std::max((ours.R - testing::to_eigen(X_WF.M)).cwiseAbs().maxCoeff(),
                                (ours.p - testing::to_eigen(X_WF.p)).cwiseAbs().maxCoeff());
      worst[f].update(e, i, std::string(kFrameNames[f]));
    }
  }
  Worst all;
  for (int f = 0; f < kNumFrames; ++f) {
    EXPECT_LT(worst[f].error, kTol)
        << "pose of frame " << kFrameNames[f] << " (rotation entries and "
        << "position, m), sample " << worst[f].sample;
    all.update(worst[f].error, worst[f].sample, worst[f].where);
  }
  report(test, "frame pose (R entries, p in m)", all);
}

// Frame Jacobians: joint columns from KDL rotated to world, base columns from KDL's frame origin.
void check_frame_jacobians(const KdlModel& kdl, std::uint64_t seed, bool random_base,
                           const char* test) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(seed);
  KDL::TreeFkSolverPos_recursive fk(kdl.tree);
  KDL::TreeJntToJacSolver jac_solver(kdl.tree);
  KDL::Jacobian J_kdl(kdl.tree.getNrOfJoints());
  FrameJacobian J_WF;
  std::array<Worst, kNumFrames> worst_joint{}, worst_base{};
  double largest_column = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q =
        random_base ? rs.configuration() : with_identity_base(rs.configuration());
    forward_kinematics(m, d, q);
    const KDL::JntArray qk = testing::kdl_joint_positions(kdl, q.tail<kNumJoints>());
    const KDL::Frame X_WB = testing::base_pose(q);
    const Mat3 R_WB = testing::to_eigen(X_WB.M);
    for (int f = 0; f < kNumFrames; ++f) {
      const std::string name(kFrameNames[f]);
      ASSERT_GE(jac_solver.JntToJac(qk, J_kdl, name), 0) << name;
      KDL::Frame X_BF;
      ASSERT_GE(fk.JntToCart(qk, X_BF, name), 0) << name;
      frame_jacobian(m, d, static_cast<Frame>(f), J_WF);

      double e_joint = 0.0;
      for (int j = 0; j < kNumJoints; ++j) {
        const auto column = J_kdl.data.col(kdl.joint[static_cast<std::size_t>(j)]);
        Vec6 expected;
        expected << R_WB * column.head<3>(), R_WB * column.tail<3>();
        e_joint = std::max(e_joint, (J_WF.col(6 + j) - expected).cwiseAbs().maxCoeff());
        largest_column = std::max(largest_column, expected.cwiseAbs().maxCoeff());
      }
      worst_joint[f].update(e_joint, i, name);

      const Vec3 r = testing::to_eigen((X_WB * X_BF).p) - testing::to_eigen(X_WB.p);
      Mat6 expected_base = Mat6::Identity();
      expected_base.block<3, 3>(0, 3) = -skew3(r);
      worst_base[f].update((J_WF.leftCols<6>() - expected_base).cwiseAbs().maxCoeff(), i, name);
    }
  }
  Worst all_joint, all_base;
  for (int f = 0; f < kNumFrames; ++f) {
    EXPECT_LT(worst_joint[f].error, kTol)
        << "joint columns of J_W" << kFrameNames[f] << ", sample " << worst_joint[f].sample;
    EXPECT_LT(worst_base[f].error, kTol)
        << "base columns of J_W" << kFrameNames[f] << ", sample " << worst_base[f].sample;
    all_joint.update(worst_joint[f].error, worst_joint[f].sample, worst_joint[f].where);
    all_base.update(worst_base[f].error, worst_base[f].sample, worst_base[f].where);
  }
  EXPECT_GT(largest_column, 0.3) << "the compared Jacobians are suspiciously small";
  report(test, "joint columns of J_WF", all_joint);
  report(test, "base columns of J_WF", all_base);
}

// Mass, CoM and the base block of the centroidal momentum matrix,
// [m I, -m [p_WCom - p_WB]x; 0, I_Com (world)], from KDL's summed segment inertias.
void check_mass_properties(const KdlModel& kdl, std::uint64_t seed, const char* test) {
  const Model& m = icub_model();
  Data d;
  RandomState rs(seed);
  Worst mass, com, base_block;
  for (int i = 0; i < kSamples; ++i) {
    const ConfigVector q = rs.configuration();
    forward_kinematics(m, d, q);
    centroidal_map(m, d);
    const testing::KdlMassProperties props =
        testing::kdl_mass_properties(kdl, testing::kdl_joint_positions(kdl, q.tail<kNumJoints>()));
    const KDL::Frame X_WB = testing::base_pose(q);
    const Mat3 R_WB = testing::to_eigen(X_WB.M);
    const Vec3 p_WB = testing::to_eigen(X_WB.p);
    const Vec3 p_WCom = R_WB * props.p_Com + p_WB;

    mass.update(std::abs(d.mass_kg - props.mass_kg), i, "kg");
    com.update((d.p_WCom - p_WCom).cwiseAbs().maxCoeff(), i, "m");
    Mat6 expected = Mat6::Zero();
    expected.block<3, 3>(0, 0) = props.mass_kg * Mat3::Identity();
    expected.block<3, 3>(0, 3) = -props.mass_kg * skew3(p_WCom - p_WB);
    expected.block<3, 3>(3, 3) = R_WB * props.I_Com * R_WB.transpose();
    base_block.update((d.A_G.leftCols<6>() - expected).cwiseAbs().maxCoeff(), i,
                      "kg, kg m, kg m^2");
  }
  EXPECT_LT(mass.error, kTol) << "total mass (kg)";
  EXPECT_LT(com.error, kTol) << "p_WCom (m), sample " << com.sample;
  EXPECT_LT(base_block.error, kTol)
      << "base columns of A_G (centroidal inertia), sample " << base_block.sample;
  EXPECT_NEAR(m.total_mass_kg, d.mass_kg, 1e-12);
  report(test, "total mass", mass);
  report(test, "p_WCom", com);
  report(test, "base block of A_G (m, m [c]x, I_Com)", base_block);
}

// A URDF in a temporary file, removed at scope exit.
struct TempUrdf {
  TempUrdf(const std::string& name, const std::string& text)
      : path((std::filesystem::temp_directory_path() /
              (name + "." + std::to_string(std::random_device{}()) + ".urdf"))
                 .string()) {
    std::ofstream(path) << text;
  }
  ~TempUrdf() { std::filesystem::remove(path); }
  TempUrdf(const TempUrdf&) = delete;
  TempUrdf& operator=(const TempUrdf&) = delete;
  std::string path;
};

// The message of the exception f throws, or "" when it throws none.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(KdlOracle, LoadErrorsNameTheFile) {
  const std::string missing = "/nonexistent/icub.urdf";
  EXPECT_NE(error_of([&] { testing::load_kdl_model(missing); }).find(missing + ": cannot open"),
            std::string::npos);
  const TempUrdf malformed("malformed", "<robot name=\"x\"><link name=\"a\">");
  EXPECT_NE(error_of([&] { testing::load_kdl_model(malformed.path); }).find(malformed.path + ": "),
            std::string::npos);
  const TempUrdf unrelated("unrelated", "<robot name=\"x\"><link name=\"a\"/></robot>");
  EXPECT_NE(error_of([&] {
              testing::load_kdl_model(unrelated.path);
            }).find(unrelated.path + ": no movable joint torso_pitch"),
            std::string::npos);
}

TEST(KdlOracle, ReducedUrdfLoadsWithTheModelsJointsAndFrames) {
  const KdlModel& kdl = reduced_kdl();
  EXPECT_EQ(kdl.tree.getNrOfJoints(), static_cast<unsigned>(kNumJoints));
  EXPECT_TRUE(kdl.locked.empty()) << "the reduced URDF still has locked joints";
  for (const std::string_view name : kFrameNames) {
    EXPECT_NE(kdl.tree.getSegment(std::string(name)), kdl.tree.getSegments().end()) << name;
  }
  // Our joint j is the KDL joint of the segment named after our body j + 1.
  for (int j = 0; j < kNumJoints; ++j) {
    const auto it = kdl.tree.getSegment(generated::kBodies[j + 1].name);
    ASSERT_NE(it, kdl.tree.getSegments().end()) << generated::kBodies[j + 1].name;
    EXPECT_EQ(it->second.q_nr, kdl.joint[static_cast<std::size_t>(j)]) << kJointNames[j];
    EXPECT_EQ(it->second.segment.getJoint().getName(), kJointNames[j]);
  }
}

TEST(KdlOracle, FramePosesMatchReducedUrdf) {
  check_frame_poses(reduced_kdl(), 101, "FramePosesMatchReducedUrdf");
}

TEST(KdlOracle, FrameJacobiansMatchReducedUrdfAtIdentityBase) {
  check_frame_jacobians(reduced_kdl(), 102, false, "FrameJacobiansMatchReducedUrdfAtIdentityBase");
}

TEST(KdlOracle, FrameJacobiansMatchReducedUrdfWithRandomBase) {
  check_frame_jacobians(reduced_kdl(), 103, true, "FrameJacobiansMatchReducedUrdfWithRandomBase");
}

TEST(KdlOracle, MassPropertiesMatchReducedUrdf) {
  check_mass_properties(reduced_kdl(), 104, "MassPropertiesMatchReducedUrdf");
}

TEST(KdlOracle, FramePosesMatchFullReferenceUrdf) {
  if (!has_reference()) GTEST_SKIP() << no_reference_message();
  EXPECT_EQ(reference_kdl().locked.size(), static_cast<std::size_t>(generated::kNumLockedJoints));
  check_frame_poses(reference_kdl(), 201, "FramePosesMatchFullReferenceUrdf");
}

TEST(KdlOracle, FrameJacobiansMatchFullReferenceUrdf) {
  if (!has_reference()) GTEST_SKIP() << no_reference_message();
  check_frame_jacobians(reference_kdl(), 202, true, "FrameJacobiansMatchFullReferenceUrdf");
}

TEST(KdlOracle, MassPropertiesMatchFullReferenceUrdf) {
  if (!has_reference()) GTEST_SKIP() << no_reference_message();
  check_mass_properties(reference_kdl(), 203, "MassPropertiesMatchFullReferenceUrdf");
}

}  // namespace
}  // namespace icub::model
