#pragma once
// Neighbours of simplices through shared faces, and connected components
// over them (the bodies of Section 3.1). Internal to the remesher.

#include <array>
#include <vector>

namespace pfem_cut::remeshing
{
  /// For each simplex, the simplex across the face opposite each vertex
  /// (−1: none), found by sorting the faces' vertex keys.
  template <int dim>
  std::vector<std::array<int, dim + 1>>
  face_neighbours(const std::vector<std::array<unsigned int, dim + 1>> &cells);

  /// Connected components of the simplices with keep[c] != 0 through faces,
  /// numbered in order of their first simplex; `component` is
  /// invalid_unsigned_int for the others. Returns the size of each.
  template <int dim>
  std::vector<unsigned int>
  label_components(const std::vector<std::array<int, dim + 1>> &nbr,
                   const std::vector<char>                     &keep,
                   std::vector<unsigned int>                   &component);
} // namespace pfem_cut::remeshing
