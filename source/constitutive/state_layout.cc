#include <pfem_cut/constitutive/state_layout.h>

#include <algorithm>

namespace pfem_cut
{
  StateLayout::StateLayout(std::initializer_list<StateField> fields)
  {
    for (const StateField &f : fields)
      add(f);
  }

  void
  StateLayout::add(const StateField &field)
  {
    field_list.push_back(field);
    offsets.push_back(names.size());
    if (field.kind == StateFieldKind::unimodular_spd_tensor)
      for (const char *c : {"_xx", "_yy", "_zz", "_xy", "_xz", "_yz"})
        names.push_back(field.name + c);
    else
      names.push_back(field.name);
  }

  const StateLayout &
  StateLayout::standard()
  {
    static const StateLayout layout{{"be", StateFieldKind::unimodular_spd_tensor},
                                    {"J", StateFieldKind::positive_scalar},
                                    {"xi", StateFieldKind::non_negative_scalar},
                                    {"xi_rate", StateFieldKind::non_negative_scalar},
                                    {"yield_stress", StateFieldKind::non_negative_scalar},
                                    {"plastic_power", StateFieldKind::non_negative_scalar}};
    return layout;
  }

  StateLayout
  StateLayout::with(std::initializer_list<StateField> more) const
  {
    StateLayout l = *this;
    for (const StateField &f : more)
      l.add(f);
    return l;
  }

  unsigned int
  StateLayout::find_value(const std::string &name) const
  {
    const auto it = std::find(names.begin(), names.end(), name);
    return it == names.end() ? dealii::numbers::invalid_unsigned_int : static_cast<unsigned int>(it - names.begin());
  }
} // namespace pfem_cut
