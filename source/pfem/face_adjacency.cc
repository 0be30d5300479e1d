// Neighbours of simplices through shared faces; connected components.
#include <deal.II/base/types.h>

#include <pfem_cut/pfem/face_adjacency.h>

#include <algorithm>
#include <utility>

namespace pfem_cut::remeshing
{
  template <int dim>
  std::vector<std::array<int, dim + 1>>
  face_neighbours(const std::vector<std::array<unsigned int, dim + 1>> &cells)
  {
    const unsigned int n = cells.size();
    std::vector<std::pair<std::array<unsigned int, dim>, unsigned int>> faces;
    faces.reserve((dim + 1) * std::size_t(n));
    for (unsigned int c = 0; c < n; ++c)
      for (unsigned int i = 0; i <= dim; ++i)
        {
          std::array<unsigned int, dim> f;
          unsigned int                  k = 0;
          for (unsigned int v = 0; v <= dim; ++v)
            if (v != i)
              f[k++] = cells[c][v];
          std::sort(f.begin(), f.end());
          faces.emplace_back(f, (dim + 1) * c + i);
        }
    std::sort(faces.begin(), faces.end());
    std::array<int, dim + 1> none;
    none.fill(-1);
    std::vector<std::array<int, dim + 1>> nbr(n, none);
    for (std::size_t i = 0; i + 1 < faces.size(); ++i)
      if (faces[i].first == faces[i + 1].first)
        {
          const unsigned int f0 = faces[i].second, f1 = faces[i + 1].second;
          nbr[f0 / (dim + 1)][f0 % (dim + 1)] = f1 / (dim + 1);
          nbr[f1 / (dim + 1)][f1 % (dim + 1)] = f0 / (dim + 1);
          ++i;
        }
    return nbr;
  }

  template <int dim>
  std::vector<unsigned int>
  label_components(const std::vector<std::array<int, dim + 1>> &nbr,
                   const std::vector<char>                     &keep,
                   std::vector<unsigned int>                   &component)
  {
    const unsigned int        nc = nbr.size();
    std::vector<unsigned int> size;
    std::vector<int>          queue;
    component.assign(nc, dealii::numbers::invalid_unsigned_int);
    for (unsigned int c0 = 0; c0 < nc; ++c0)
      if (keep[c0] && component[c0] == dealii::numbers::invalid_unsigned_int)
        {
          const unsigned int b = size.size();
          queue.assign(1, c0);
          component[c0] = b;
          for (std::size_t k = 0; k < queue.size(); ++k)
            for (const int n : nbr[queue[k]])
              if (n >= 0 && keep[n] && component[n] == dealii::numbers::invalid_unsigned_int)
                {
                  component[n] = b;
                  queue.push_back(n);
                }
          size.push_back(queue.size());
        }
    return size;
  }

  template std::vector<std::array<int, 3>> face_neighbours<2>(const std::vector<std::array<unsigned int, 3>> &);
  template std::vector<std::array<int, 4>> face_neighbours<3>(const std::vector<std::array<unsigned int, 4>> &);
  template std::vector<unsigned int>
  label_components<2>(const std::vector<std::array<int, 3>> &, const std::vector<char> &, std::vector<unsigned int> &);
  template std::vector<unsigned int>
  label_components<3>(const std::vector<std::array<int, 4>> &, const std::vector<char> &, std::vector<unsigned int> &);
} // namespace pfem_cut::remeshing
