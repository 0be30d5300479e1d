#pragma once

#include <deal.II/base/tensor.h>

#include <pfem_cut/mechanics/mixed_mechanics.h>
#include <pfem_cut/pfem/particle_cloud.h>
#include <pfem_cut/thermal/staggered_thermal.h>

#include <string>
#include <vector>

namespace pfem_cut
{
  /**
   * A physics' nodal fields as the particles carry them through a remesh
   * (Section 3, points 2–3 and 6): it names its fields, writes them into the
   * cloud of the old mesh and reads them back from the cloud of the new one,
   * always by name.
   */
  template <int dim>
  class ParticleFieldCarrier
  {
  public:
    virtual ~ParticleFieldCarrier() = default;
    /// The names of the fields this physics carries.
    virtual std::vector<std::string> field_names() const = 0;
    /// Writes the fields into `cloud` (particle k = vertex k of the current
    /// mesh); the cloud has the fields of field_names() already.
    virtual void pack(ParticleCloud<dim> &cloud) const = 0;
    /// Takes the fields from `cloud` (particle k = vertex k of the new mesh).
    virtual void unpack(const ParticleCloud<dim> &cloud) = 0;
    /// Whether unpack() only reads the new triangulation, so that it may run
    /// on another core while the mechanics build their DoFs.
    virtual bool unpacks_concurrently() const { return false; }
  };

  /// The field names of every carrier, in the carriers' order.
  template <int dim>
  std::vector<std::string> carried_field_names(const std::vector<ParticleFieldCarrier<dim> *> &carriers);

  /// The mechanics' nodal fields: total displacement "ux","uy"(,"uz"), the
  /// last step's increment "dux","duy"(,"duz") (the extrapolated initial
  /// guess of the next Newton step) and the Kirchhoff pressure "p".
  template <int dim>
  class MechanicsParticleFields : public ParticleFieldCarrier<dim>
  {
  public:
    /// `displacement`: the per-vertex total displacement, owned by the caller.
    MechanicsParticleFields(MixedMechanics<dim> &mechanics, std::vector<Tensor<1, dim>> &displacement);
    std::vector<std::string> field_names() const override;
    void                     pack(ParticleCloud<dim> &cloud) const override;
    void                     unpack(const ParticleCloud<dim> &cloud) override;

  private:
    MixedMechanics<dim>         &mechanics;
    std::vector<Tensor<1, dim>> &displacement;
  };

  /// The temperature "T" of the staggered thermal step (none when the scene
  /// is isothermal).
  template <int dim>
  class ThermalParticleFields : public ParticleFieldCarrier<dim>
  {
  public:
    explicit ThermalParticleFields(StaggeredThermal<dim> &thermal);
    std::vector<std::string> field_names() const override;
    void                     pack(ParticleCloud<dim> &cloud) const override;
    void                     unpack(const ParticleCloud<dim> &cloud) override;
    /// The heat equation's DoFs, layout and matrix depend on the mesh only.
    bool unpacks_concurrently() const override { return true; }

  private:
    StaggeredThermal<dim> &thermal;
  };
  /**
   * Each particle's own material state for the increment transfer
   * (`Remeshing/State transfer = increment`, transfer::
   * smooth_increment_to_vertices): the state layout's values under the
   * names transfer::history_field_names(). The remesh writes the new values
   * into these fields; particles inserted by the remesh get them by
   * interpolation, like every field. The particles start from the virgin
   * state, as the material points do (MixedMechanics::setup).
   */
  template <int dim>
  class ParticleStateHistory : public ParticleFieldCarrier<dim>
  {
  public:
    explicit ParticleStateHistory(const ConstitutiveModel &model);
    std::vector<std::string> field_names() const override;
    void                     pack(ParticleCloud<dim> &cloud) const override;
    void                     unpack(const ParticleCloud<dim> &cloud) override;

  private:
    const ConstitutiveModel &model;
    /// n_values() per particle, in particle order; empty = all virgin.
    std::vector<double> values;
  };
} // namespace pfem_cut
