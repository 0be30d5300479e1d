#pragma once

#include <deal.II/base/numbers.h>

#include <initializer_list>
#include <string>
#include <vector>

namespace pfem_cut
{
  /**
   * How the remeshing transfer (Section 3, points 2 and 6) may treat one
   * history field: the bounds it restores after the Gauss → node smoothing
   * and after the node → Gauss interpolation.
   */
  enum class StateFieldKind
  {
    /// A symmetric positive definite 3x3 tensor with det = 1 (b̄ᵉ): six
    /// values in the order xx yy zz xy xz yz. A smoothed value that is not
    /// SPD falls back to the patch average; both transfers rescale det to 1.
    unimodular_spd_tensor,
    /// A scalar > 0 (J): a smoothed value ≤ 0 falls back to the patch average.
    positive_scalar,
    /// A scalar ≥ 0 (ξ, ξ̇, σ_y, plastic power): clipped at 0.
    non_negative_scalar,
    /// A scalar without bounds.
    free_scalar
  };

  /// One named history field of a model.
  struct StateField
  {
    std::string    name;
    StateFieldKind kind;
    unsigned int   n_values() const { return kind == StateFieldKind::unimodular_spd_tensor ? 6 : 1; }
  };

  /**
   * The ordered, named history fields a model carries across a remesh
   * (ConstitutiveModel::state_layout), flattened into values: a tensor field
   * "be" gives the values be_xx be_yy be_zz be_xy be_xz be_yz, a scalar
   * field one value of its own name. The transfer smooths and interpolates
   * the values and restores each field's bounds; the model packs and
   * unpacks a MaterialState to and from them.
   */
  class StateLayout
  {
  public:
    StateLayout(std::initializer_list<StateField> fields);

    /// The fields of MaterialState's own members, in this order: be (b̄ᵉ),
    /// J, xi, xi_rate, yield_stress, plastic_power (σ_y ξ̇, derived: packed
    /// for the refinement indicator of Section 3.2, never unpacked).
    static const StateLayout &standard();

    /// This layout followed by `more`.
    StateLayout with(std::initializer_list<StateField> more) const;

    const std::vector<StateField> &fields() const { return field_list; }
    /// Offset of field i's first value.
    unsigned int offset(unsigned int i) const { return offsets[i]; }
    unsigned int n_values() const { return names.size(); }
    /// One name per value (the particle-cloud field names).
    const std::vector<std::string> &value_names() const { return names; }
    /// Offset of the value named `name`, or numbers::invalid_unsigned_int.
    unsigned int find_value(const std::string &name) const;

  private:
    void add(const StateField &field);

    std::vector<StateField>   field_list;
    std::vector<unsigned int> offsets;
    std::vector<std::string>  names;
  };
} // namespace pfem_cut
