#include <gtest/gtest.h>

#include <filesystem>
#include <unistd.h>

#include "auger/core/error.hpp"
#include "auger/io/atomic_file.hpp"
#include "auger/io/vtk_writer.hpp"

using namespace auger::io;
namespace fs = std::filesystem;

TEST(VtkWriter, ParticlesRoundTripThroughVtkReader) {
  const auto dir = fs::temp_directory_path() / ("auger_vtk_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::vector<double> xyz{0, 0, 0, 1, 2, 3, -1.5, 0.25, 1e-7};
  const std::vector<PointField> fields{{"radius", 1, {1e-3, 2e-3, 3e-3}}, {"velocity", 3, {1, 0, 0, 0, 1, 0, 0, 0, 1}}};
  write_points_vtp(dir / "p_0000.vtp", xyz, fields);
  const auto back = read_vtp(dir / "p_0000.vtp");
  EXPECT_EQ(back.xyz, xyz);  // binary appended doubles: exact
  ASSERT_EQ(back.fields.size(), 2u);
  EXPECT_EQ(back.fields[0].name, "radius");
  EXPECT_EQ(back.fields[0].values, fields[0].values);
  EXPECT_EQ(back.fields[1].components, 3);
  EXPECT_EQ(back.fields[1].values, fields[1].values);
  // only the finished file remains: no temporaries
  int files = 0;
  for (auto& e : fs::directory_iterator(dir)) { (void)e; ++files; }
  EXPECT_EQ(files, 1);
  fs::remove_all(dir);
}

TEST(VtkWriter, TrianglesAndCollection) {
  const auto dir = fs::temp_directory_path() / ("auger_vtk_test2_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  write_triangles_vtp(dir / "s.vtp", {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, {{0, 1, 2}, {1, 3, 2}});
  EXPECT_EQ(read_vtp(dir / "s.vtp").n_triangles, 2u);
  EXPECT_THROW(write_triangles_vtp(dir / "bad.vtp", {0, 0, 0}, {{0, 1, 2}}), auger::Error);
  write_pvd(dir / "run.pvd", {{0.0, "s.vtp", 0}, {0.5, "s.vtp", 0}});
  const std::string pvd = read_file(dir / "run.pvd");
  EXPECT_NE(pvd.find("timestep=\"0.5\""), std::string::npos);
  fs::remove_all(dir);
}
