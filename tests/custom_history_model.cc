// A constitutive model with history of its own, defined and registered in
// this file only: J2 plasticity plus two scalar history variables, named in
// its state layout and packed into MaterialState::history, which the
// remeshing transfer carries by name without any edit elsewhere:
//  * damage D, a non-negative scalar that grows with the plastic strain,
//    D_{n+1} = D_n + (ξ_{n+1} − ξ_n), so that D = ξ at every point
//    (analytically; both are smoothed and interpolated by the same linear
//    operators with the same bounds);
//  * age a, a free scalar, a_{n+1} = a_n + Δt: the same at every point,
//    a = t_n at the start of step n + 1, a constant field that the
//    linear-fit smoothing and the P1 interpolation reproduce.
// The scene: a 1 mm block sheared by its top face (1 m/s in x, bottom
// fixed), remeshed at every step (prm/validation/upsetting_remesh.prm with
// the boundary conditions overridden), 51 steps = 50 remeshes.
// The model records the committed state it sees at every update, i.e. the
// transferred one after each remesh; after the run:
//  * max |D − ξ| ≤ TOL_DAMAGE · max ξ;
//  * the ages of one step agree to TOL_AGE (relative) at all points, and
//    equal the step's start time t_n to TOL_TIME (statistics.csv's digits);
//  * at least 50 remeshes and plastic flow (max ξ > 0.01) happened.
#include <pfem_cut/constitutive/j2_plasticity.h>

#include <deal.II/base/mpi.h>

#include "scene_runner.h"

#include <cmath>
#include <iostream>
#include <map>
#include <mutex>

namespace my_models
{
  using namespace pfem_cut;

  /// What the model saw in the committed states: recorded in update().
  struct HistoryRecord
  {
    std::mutex                                    lock;
    double                                        max_damage_error = 0, max_xi = 0;
    /// (min a, max a) of the committed ages, binned by a in ns.
    std::map<long, std::pair<double, double>>     age_range;
  };
  HistoryRecord record;

  /// J2 plasticity with damage D = history[0] and age a = history[1].
  class J2WithDamageAndAge : public J2Plasticity
  {
  public:
    static constexpr unsigned int damage = 0, age = 1;

    static void declare_parameters(ParameterHandler &prm) { J2Plasticity::declare_parameters(prm); }

    const StateLayout &
    state_layout() const override
    {
      static const StateLayout layout = StateLayout::standard().with(
        {{"damage", StateFieldKind::non_negative_scalar}, {"age", StateFieldKind::free_scalar}});
      return layout;
    }

    void
    pack_state(const MaterialState &state, double *values) const override
    {
      J2Plasticity::pack_state(state, values);
      const unsigned int n = StateLayout::standard().n_values();
      values[n]            = state.history[damage];
      values[n + 1]        = state.history[age];
    }

    void
    unpack_state(const double *values, MaterialState &state) const override
    {
      J2Plasticity::unpack_state(values, state);
      const unsigned int n  = StateLayout::standard().n_values();
      state.history[damage] = values[n];
      state.history[age]    = values[n + 1];
    }

    void
    update(const StrainIncrement &inc, const MaterialState &committed, MaterialState &trial,
           StressResponse &response) const override
    {
      J2Plasticity::update(inc, committed, trial, response);
      trial.history[damage] = committed.history[damage] + (trial.xi - committed.xi);
      trial.history[age]    = committed.history[age] + inc.dt;
      std::lock_guard<std::mutex> guard(record.lock);
      record.max_damage_error = std::max(record.max_damage_error, std::abs(committed.history[damage] - committed.xi));
      record.max_xi           = std::max(record.max_xi, committed.xi);
      const long bin          = std::lround(committed.history[age] * 1e9);
      auto       it           = record.age_range.try_emplace(bin, committed.history[age], committed.history[age]).first;
      it->second.first        = std::min(it->second.first, committed.history[age]);
      it->second.second       = std::max(it->second.second, committed.history[age]);
    }
  };

  PFEM_CUT_REGISTER_CONSTITUTIVE_MODEL(J2WithDamageAndAge, "J2 with damage and age",
                                       "J2 plasticity with a damage counter and an age as history")
} // namespace my_models

int
main(int argc, char **argv)
{
  using namespace pfem_cut;
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  constexpr double TOL_DAMAGE = 1e-12, TOL_AGE = 1e-12, TOL_TIME = 1e-9;
  const std::vector<std::string> use = {"Constitutive model/Model name=J2 with damage and age",
                                        "Constitutive model/J2 with damage and age/Hardening law=johnson cook",
                                        "Boundary conditions/Fixed=2: xy",
                                        "Boundary conditions/Velocity=3: xy = 1 0",
                                        "Time/Number of steps=51"};
  const int  rc      = testing::run_scene("prm/validation/upsetting_remesh.prm", "custom_history_model", use);
  const auto summary = testing::read_summary("custom_history_model");
  const double remeshes = summary.count("remeshes") ? summary.at("remeshes") : -1;

  // Every committed age must be the end time t_n of a step (or 0) and the
  // same at every point: the spread within a bin against TOL_AGE, the value
  // against statistics.csv's time column, printed to 11 digits (TOL_TIME).
  std::vector<double> times = testing::read_csv("custom_history_model/statistics.csv").column("time");
  times.insert(times.begin(), 0.0);
  double worst_spread = 0, worst_time = 0;
  for (const auto &[bin, range] : my_models::record.age_range)
    if (bin > 0)
      {
        double t = times[0];
        for (const double tn : times)
          if (std::abs(tn - range.first) < std::abs(t - range.first))
            t = tn;
        worst_spread = std::max(worst_spread, (range.second - range.first) / t);
        worst_time   = std::max({worst_time, std::abs(range.first - t) / t, std::abs(range.second - t) / t});
      }
  const bool age_ok = worst_spread <= TOL_AGE && worst_time <= TOL_TIME;
  const auto &r          = my_models::record;
  const bool  ran        = rc == 0 && remeshes >= 50 && r.age_range.size() >= 51 && r.max_xi > 0.01;
  const bool  damage_ok  = r.max_damage_error <= TOL_DAMAGE * r.max_xi;
  std::cout << (ran ? "PASS" : "FAIL") << ": sheared block, exit code " << rc << ", " << remeshes << " remeshes, "
            << r.age_range.size() << " steps seen, max xi " << r.max_xi << std::endl;
  std::cout << (damage_ok ? "PASS" : "FAIL") << ": damage = xi after the remeshes, max |D - xi| "
            << r.max_damage_error << " (tolerance " << TOL_DAMAGE << " max xi)" << std::endl;
  std::cout << (age_ok ? "PASS" : "FAIL") << ": age = t_n at every point, max relative spread " << worst_spread
            << " (tolerance " << TOL_AGE << "), max relative deviation from t_n " << worst_time << " (tolerance "
            << TOL_TIME << ")" << std::endl;
  return ran && damage_ok && age_ok ? 0 : 1;
}
