// ASCII STL: what is written reads back (facet count, vertices bit for bit, unit right-hand normals), and the
// reader names the line of a malformed file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "auger/core/error.hpp"
#include "auger/io/stl_writer.hpp"

namespace auger::io {
namespace {

std::filesystem::path scratch(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("auger_stl_" + name + "_" + std::to_string(::getpid()) + ".stl");
}

TEST(StlWriter, WritesFacetsThatReadBack) {
  // A unit tetrahedron, counter-clockwise seen from outside: every normal points away from the centroid.
  const std::vector<double> xyz = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1.0 / 3.0};
  const std::vector<std::array<std::size_t, 3>> tris = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  const auto path = scratch("tetra");
  write_ascii_stl(path, "tetra", xyz, tris);
  const StlSolid s = read_ascii_stl(path);
  EXPECT_EQ(s.name, "tetra");
  ASSERT_EQ(s.facets.size(), 4u);
  for (std::size_t f = 0; f < 4; ++f) {
    double centre[3] = {0, 0, 0}, len2 = 0.0, along = 0.0;
    for (int v = 0; v < 3; ++v) {
      for (int d = 0; d < 3; ++d) {
        EXPECT_EQ(s.facets[f].vertex[v][d], xyz[3 * tris[f][v] + d]);  // 17 digits: exact
        centre[d] += s.facets[f].vertex[v][d] / 3.0;
      }
    }
    for (int d = 0; d < 3; ++d) {
      len2 += s.facets[f].normal[d] * s.facets[f].normal[d];
      along += s.facets[f].normal[d] * (centre[d] - (d == 2 ? 1.0 / 12.0 : 0.25));  // from the body's centroid
    }
    EXPECT_NEAR(len2, 1.0, 1e-8);
    EXPECT_GT(along, 0.0) << "facet " << f;
  }
  std::filesystem::remove(path);
}

TEST(StlWriter, RefusesDegenerateTrianglesAndBadIndices) {
  const auto path = scratch("bad");
  EXPECT_THROW(write_ascii_stl(path, "x", {0, 0, 0, 1, 0, 0, 2, 0, 0}, {{0, 1, 2}}), Error);
  EXPECT_THROW(write_ascii_stl(path, "x", {0, 0, 0, 1, 0, 0, 0, 1, 0}, {{0, 1, 3}}), Error);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(StlReader, NamesTheLineOfAMalformedFile) {
  const auto path = scratch("malformed");
  const auto expect_error = [&](const std::string& text, const std::string& line) {
    std::ofstream(path) << text;
    try {
      read_ascii_stl(path);
      FAIL() << "expected an InputError for:\n" << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("line " + line), std::string::npos) << e.what();
    }
  };
  const std::string facet =
      "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
  expect_error("solid a\n" + facet, "9");                                                               // no endsolid
  expect_error("solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n", "6");  // 2 vertices
  expect_error("solid a\nfacet normal 0 x 1\n", "2");                                                   // not a number
  expect_error("facet normal 0 0 1\n", "1");                                                            // no solid
  expect_error("solid a\n" + facet + "endsolid a\nsolid b\n", "10");  // text after the end
  std::ofstream(path) << "solid a\n" + facet + facet + "endsolid a\n";
  EXPECT_EQ(read_ascii_stl(path).facets.size(), 2u);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace auger::io
