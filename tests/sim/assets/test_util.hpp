#pragma once
// Helpers shared by the asset tests: scratch directories, error expectations, mesh checks.
#include <gtest/gtest.h>

#include <unistd.h>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "engine/core/error.hpp"
#include "sim/assets/mesh.hpp"

namespace eta::sim::testing {

// A fresh, empty directory under the system temp dir, removed when the object goes away.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("eta_assets_" + tag + "_" + (info ? std::string(info->name()) : "x") + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// Runs `body`, expects eta::Error of `kind` whose message contains every one of `needles`.
inline void ExpectError(ErrorKind kind, const std::function<void()>& body,
                        const std::vector<std::string>& needles) {
  try {
    body();
    ADD_FAILURE() << "expected eta::Error(" << ToString(kind) << ")";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    for (const auto& needle : needles) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos)
          << "message '" << e.what() << "' lacks '" << needle << "'";
    }
  }
}

// Closed, consistently outward-wound and with vertex normals agreeing with the faces.
inline ::testing::AssertionResult IsClosedOutwardShell(const TriangleMesh& mesh) {
  const MeshTopology t = AnalyzeTopology(mesh);
  if (!t.closed()) {
    return ::testing::AssertionFailure()
           << "boundary " << t.boundary_edges << ", non-manifold " << t.non_manifold_edges
           << ", misoriented " << t.misoriented_edges << ", degenerate " << t.degenerate_triangles;
  }
  if (!(t.signed_volume > 0.0)) {
    return ::testing::AssertionFailure()
           << "signed volume " << t.signed_volume << " is not positive";
  }
  for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) {
    const Eigen::Vector3f& a = mesh.positions[mesh.indices[i]];
    const Eigen::Vector3f face =
        (mesh.positions[mesh.indices[i + 1]] - a).cross(mesh.positions[mesh.indices[i + 2]] - a);
    for (int k = 0; k < 3; ++k) {
      if (!(face.dot(mesh.normals[mesh.indices[i + k]]) > 0.0f)) {
        return ::testing::AssertionFailure()
               << "triangle " << i / 3 << ": vertex normal points against the face";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace eta::sim::testing
