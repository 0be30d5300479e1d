#include <pfem_cut/constitutive/hardening/linear.h>
#include <pfem_cut/base/input_error.h>

namespace pfem_cut
{
  LinearHardening::LinearHardening(double sigma0, double H) : sigma0(sigma0), H(H) {}

  void
  LinearHardening::declare_parameters(ParameterHandler &prm)
  {
    prm.declare_entry("Initial yield stress", "860e6", Patterns::Double(), "σ0 [Pa].");
    prm.declare_entry("Hardening modulus", "0", Patterns::Double(), "H [Pa]: σ_y = σ0 + H ξ.");
  }

  std::unique_ptr<HardeningLaw>
  LinearHardening::create(ParameterHandler &prm)
  {
    const double s0 = prm.get_double("Initial yield stress");
    const double H  = prm.get_double("Hardening modulus");
    require_input(s0 > 0, "Initial yield stress", "must be > 0");
    return std::make_unique<LinearHardening>(s0, H);
  }

  FlowStress
  LinearHardening::flow_stress(double xi, double, double) const
  {
    return {sigma0 + H * xi, H, 0.0};
  }

  PFEM_CUT_REGISTER_HARDENING_LAW(LinearHardening, "linear", "σ_y = σ0 + H ξ")
} // namespace pfem_cut
