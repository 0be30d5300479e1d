#include <pfem_cut/linear_algebra/owned_rows_matrix.h>

#include <algorithm>
#include <utility>

namespace pfem_cut
{
  void
  OwnedRowsMatrix::build(const int *row_ptr, const int *cols, const std::vector<int> &rows,
                         const std::vector<int> &row_index, const std::vector<int> &column_index,
                         const Epetra_Map &row_map, const Epetra_Map &domain_map)
  {
    std::vector<int> entries(rows.size(), 0);
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (int k = row_ptr[rows[i]]; k < row_ptr[rows[i] + 1]; ++k)
        entries[i] += column_index[cols[k]] >= 0;
    m = std::make_unique<Epetra_CrsMatrix>(Copy, row_map, entries.data(), true);
    std::vector<int>    indices;
    std::vector<double> zeros;
    for (std::size_t i = 0; i < rows.size(); ++i)
      {
        indices.clear();
        for (int k = row_ptr[rows[i]]; k < row_ptr[rows[i] + 1]; ++k)
          if (column_index[cols[k]] >= 0)
            indices.push_back(column_index[cols[k]]);
        zeros.assign(indices.size(), 0.0);
        m->InsertGlobalValues(row_index[rows[i]], indices.size(), zeros.data(), indices.data());
      }
    m->FillComplete(domain_map, row_map);
    m->OptimizeStorage();

    // Where each local entry comes from: its row's CSR entries by new
    // column index, looked up by the global index of the local column.
    int    *local_ptr = nullptr, *local_cols = nullptr;
    double *local_values = nullptr;
    m->ExtractCrsDataPointers(local_ptr, local_cols, local_values);
    source.assign(local_ptr[rows.size()], -1);
    std::vector<std::pair<int, int>> by_column;
    for (std::size_t i = 0; i < rows.size(); ++i)
      {
        by_column.clear();
        for (int k = row_ptr[rows[i]]; k < row_ptr[rows[i] + 1]; ++k)
          if (column_index[cols[k]] >= 0)
            by_column.emplace_back(column_index[cols[k]], k);
        std::sort(by_column.begin(), by_column.end());
        for (int k = local_ptr[i]; k < local_ptr[i + 1]; ++k)
          {
            const int  global = m->ColMap().GID(local_cols[k]);
            const auto it     = std::lower_bound(by_column.begin(), by_column.end(), std::make_pair(global, -1));
            source[k]         = it->second;
          }
      }
  }

  void
  OwnedRowsMatrix::update(const double *csr_values)
  {
    int    *local_ptr = nullptr, *local_cols = nullptr;
    double *local_values = nullptr;
    m->ExtractCrsDataPointers(local_ptr, local_cols, local_values);
    for (std::size_t k = 0; k < source.size(); ++k)
      local_values[k] = csr_values[source[k]];
  }
} // namespace pfem_cut
