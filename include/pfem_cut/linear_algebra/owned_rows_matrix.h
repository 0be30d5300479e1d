#pragma once

#include <Epetra_CrsMatrix.h>
#include <Epetra_Map.h>

#include <memory>
#include <vector>

namespace pfem_cut
{
  /**
   * A distributed Epetra matrix made of some rows of a replicated CSR
   * matrix (every rank holds the whole CSR arrays; each owns some rows):
   * the rows this rank owns, with their columns renumbered, and the columns
   * that map to no index dropped. Made once per sparsity pattern (build());
   * afterwards update() copies the values in, entry by entry, without any
   * search or allocation.
   */
  class OwnedRowsMatrix
  {
  public:
    /**
     * `rows`: the CSR rows this rank owns, in the order of `row_map`'s
     * local indices; `row_index[r]` and `column_index[c]`: the global index
     * of CSR row r and column c in the new matrix (−1: dropped). `domain_map`
     * distributes the columns.
     */
    void build(const int *row_ptr, const int *cols, const std::vector<int> &rows, const std::vector<int> &row_index,
               const std::vector<int> &column_index, const Epetra_Map &row_map, const Epetra_Map &domain_map);
    /// The values of the CSR matrix `build()` was given the pattern of.
    void update(const double *csr_values);

    Epetra_CrsMatrix       &matrix() { return *m; }
    const Epetra_CrsMatrix &matrix() const { return *m; }

  private:
    std::unique_ptr<Epetra_CrsMatrix> m;
    std::vector<int>                  source; ///< CSR position of each local entry
  };
} // namespace pfem_cut
