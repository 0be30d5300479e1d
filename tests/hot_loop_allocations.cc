// The rule "hot loops (assembly, return mapping, remeshing) allocate nothing
// per quadrature point", measured: this executable replaces the
// global operator new / delete (every standard variant: plain, array,
// nothrow, sized, aligned) by versions that count the allocations made while
// a measured region is open (glibc's malloc/free underneath). It also
// interposes the C allocation functions (malloc, calloc, realloc,
// posix_memalign, aligned_alloc, memalign) and counts them separately:
// deal.II's Vector, FullMatrix and Table allocate through AlignedVector,
// i.e. posix_memalign, not operator new, and a FullMatrix made per cell
// would otherwise go unseen. Each routine is called once to warm up
// (capacities grow, static tables, the TBB arena), then measured over a few
// calls, on two meshes of N and 4N cells, in 2D and 3D:
//  1. J2Plasticity::update (Johnson–Cook; elastic, return mapping, hot and
//     fast) and NeoHooke::update: exactly 0 allocations per call;
//  2. MixedMechanics<dim>::assemble, residual and tangent, without and with
//     the penalty contact (with friction), and with a dead traction on a
//     face, at a converged iterate of a compression step in which the
//     return mapping runs: as many allocations per call on 4N cells as on N
//     (a per-call constant is allowed, nothing per cell, face or quadrature
//     point);
//  3. HeatEquation<dim>::assemble, residual and tangent: volume terms;
//     lumped capacity with a θ-dependent source model; Dirichlet, flux and
//     convection faces: likewise;
//  4. transfer::smooth_to_vertices and interpolate_to_quadrature (their
//     comments promise no per-vertex allocation): likewise; the Remesher
//     (CGAL, per-remesh vectors) and solve_step (linear solver) are
//     measured and printed; the remesh is only required to allocate at most
//     linearly in the number of particles.
// assemble() of both solvers is private; the test reaches it through the
// explicit-instantiation access rule ([temp.spec]: access checking does not
// apply to the names in an explicit instantiation), without touching the
// library.
//
// The assembly runs single-threaded (MPI_InitFinalize(…, 1), i.e.
// MultithreadInfo::set_thread_limit(1)): with more threads TBB splits the
// cell range differently from call to call and worker threads start,
// steal and keep their own task bookkeeping, so the count would measure
// the scheduler, not the loop; the loop body is the same for any number of
// threads.
//
// To see where the allocations of a routine come from, run with
// HOT_LOOP_ALLOCATIONS_TRACE=<part of its label>, e.g.
// HOT_LOOP_ALLOCATIONS_TRACE="2D MixedMechanics::assemble tangent":
// the distinct call stacks of the allocations of one call of each matching
// region are printed on stderr with their counts, each frame as "file
// +offset symbol" (pipe through c++filt; addr2line -e file offset gives the
// source line, the library is built with -g).
#include <deal.II/base/mpi.h>
#include <deal.II/base/multithread_info.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/grid/tria.h>

#include <pfem_cut/constitutive/j2_plasticity.h>
#include <pfem_cut/contact/penalty_contact.h>
#include <pfem_cut/contact/rigid_tool.h>
#include <pfem_cut/mechanics/mixed_mechanics.h>
#include <pfem_cut/pfem/remesher.h>
#include <pfem_cut/pfem/transfer.h>
#include <pfem_cut/thermal/heat_equation.h>

#include "pfem_test_utils.h"
#include "test_checks.h"

#include <dlfcn.h>
#include <execinfo.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

// ------------------------------------------------------------ counting new

extern "C"
{
  // glibc's allocator proper, under the interposed names below.
  void *__libc_malloc(std::size_t);
  void *__libc_calloc(std::size_t, std::size_t);
  void *__libc_realloc(void *, std::size_t);
  void *__libc_memalign(std::size_t, std::size_t);
  void  __libc_free(void *);
}

namespace allocation_counter
{
  std::atomic<bool> counting{false};
  /// operator new calls, operator delete calls, C allocation calls, bytes.
  std::atomic<long> allocations{0}, deallocations{0}, c_allocations{0}, bytes{0};
  const char       *trace_filter = nullptr; // HOT_LOOP_ALLOCATIONS_TRACE
  thread_local bool in_trace     = false;

  /// Trace mode: the distinct call stacks of the allocations of one
  /// measured call, with their counts, in fixed storage (no allocation).
  struct Stack
  {
    void       *frames[32];
    int         n_frames;
    const char *kind;
    long        count, bytes;
  };
  Stack        stacks[512];
  unsigned int n_stacks = 0;
  bool         tracing  = false;

  inline void
  note(std::size_t n, std::atomic<long> &counter, const char *kind)
  {
    if (!counting.load(std::memory_order_relaxed))
      return;
    counter.fetch_add(1, std::memory_order_relaxed);
    bytes.fetch_add(long(n), std::memory_order_relaxed);
    if (tracing && !in_trace)
      {
        in_trace = true; // backtrace() itself may allocate: not counted
        Stack s;
        s.n_frames = backtrace(s.frames, 32);
        s.kind     = kind;
        unsigned int k = 0;
        while (k < n_stacks && !(stacks[k].n_frames == s.n_frames && stacks[k].kind == kind &&
                                 std::memcmp(stacks[k].frames, s.frames, sizeof(void *) * s.n_frames) == 0))
          ++k;
        if (k == n_stacks && n_stacks < 512)
          {
            s.count = s.bytes = 0;
            stacks[n_stacks++] = s;
          }
        if (k < n_stacks)
          {
            ++stacks[k].count;
            stacks[k].bytes += long(n);
          }
        in_trace = false;
      }
  }

  /// Prints the recorded stacks, most frequent first.
  inline void
  print_stacks(const char *what)
  {
    std::fprintf(stderr, "=== %s: %u distinct allocation call stacks in one call\n", what, n_stacks);
    std::sort(stacks, stacks + n_stacks, [](const Stack &a, const Stack &b) { return a.count > b.count; });
    for (unsigned int k = 0; k < n_stacks; ++k)
      {
        std::fprintf(stderr, "--- %ld x %s (%ld bytes in all):\n", stacks[k].count, stacks[k].kind, stacks[k].bytes);
        // Frame 0 is note(), 1 the allocation function. Each frame as
        // "file +offset symbol", the offset that of the call instruction
        // (return address − 1) in that file, for addr2line -e file offset.
        for (int f = 1; f < stacks[k].n_frames; ++f)
          {
            const char *address = static_cast<const char *>(stacks[k].frames[f]) - 1;
            Dl_info     info;
            if (dladdr(address, &info) && info.dli_fname)
              std::fprintf(stderr, "    %s +0x%lx %s\n", info.dli_fname,
                           static_cast<unsigned long>(address - static_cast<const char *>(info.dli_fbase)),
                           info.dli_sname ? info.dli_sname : "?");
            else
              std::fprintf(stderr, "    %p\n", stacks[k].frames[f]);
          }
      }
    n_stacks = 0;
  }

  inline void *
  allocate(std::size_t n)
  {
    note(n, allocations, "operator new");
    return __libc_malloc(n ? n : 1);
  }

  inline void *
  allocate(std::size_t n, std::align_val_t alignment)
  {
    note(n, allocations, "aligned operator new");
    return __libc_memalign(std::max<std::size_t>(std::size_t(alignment), sizeof(void *)), n ? n : 1);
  }

  inline void
  release(void *p) noexcept
  {
    if (!p)
      return;
    if (counting.load(std::memory_order_relaxed))
      deallocations.fetch_add(1, std::memory_order_relaxed);
    __libc_free(p);
  }

  inline void *
  checked(void *p)
  {
    if (!p)
      throw std::bad_alloc();
    return p;
  }
} // namespace allocation_counter

extern "C"
{
  void *
  malloc(std::size_t n)
  {
    allocation_counter::note(n, allocation_counter::c_allocations, "malloc");
    return __libc_malloc(n);
  }
  void *
  calloc(std::size_t n, std::size_t size)
  {
    allocation_counter::note(n * size, allocation_counter::c_allocations, "calloc");
    return __libc_calloc(n, size);
  }
  void *
  realloc(void *p, std::size_t n)
  {
    allocation_counter::note(n, allocation_counter::c_allocations, "realloc");
    return __libc_realloc(p, n);
  }
  int
  posix_memalign(void **p, std::size_t alignment, std::size_t n)
  {
    allocation_counter::note(n, allocation_counter::c_allocations, "posix_memalign");
    *p = __libc_memalign(alignment, n);
    return *p || n == 0 ? 0 : ENOMEM;
  }
  void *
  aligned_alloc(std::size_t alignment, std::size_t n)
  {
    allocation_counter::note(n, allocation_counter::c_allocations, "aligned_alloc");
    return __libc_memalign(alignment, n);
  }
  void *
  memalign(std::size_t alignment, std::size_t n)
  {
    allocation_counter::note(n, allocation_counter::c_allocations, "memalign");
    return __libc_memalign(alignment, n);
  }
}

namespace ac = allocation_counter;

void *operator new(std::size_t n) { return ac::checked(ac::allocate(n)); }
void *operator new[](std::size_t n) { return ac::checked(ac::allocate(n)); }
void *operator new(std::size_t n, const std::nothrow_t &) noexcept { return ac::allocate(n); }
void *operator new[](std::size_t n, const std::nothrow_t &) noexcept { return ac::allocate(n); }
void *operator new(std::size_t n, std::align_val_t a) { return ac::checked(ac::allocate(n, a)); }
void *operator new[](std::size_t n, std::align_val_t a) { return ac::checked(ac::allocate(n, a)); }
void *operator new(std::size_t n, std::align_val_t a, const std::nothrow_t &) noexcept { return ac::allocate(n, a); }
void *operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t &) noexcept { return ac::allocate(n, a); }

void operator delete(void *p) noexcept { ac::release(p); }
void operator delete[](void *p) noexcept { ac::release(p); }
void operator delete(void *p, const std::nothrow_t &) noexcept { ac::release(p); }
void operator delete[](void *p, const std::nothrow_t &) noexcept { ac::release(p); }
void operator delete(void *p, std::size_t) noexcept { ac::release(p); }
void operator delete[](void *p, std::size_t) noexcept { ac::release(p); }
void operator delete(void *p, std::align_val_t) noexcept { ac::release(p); }
void operator delete[](void *p, std::align_val_t) noexcept { ac::release(p); }
void operator delete(void *p, std::align_val_t, const std::nothrow_t &) noexcept { ac::release(p); }
void operator delete[](void *p, std::align_val_t, const std::nothrow_t &) noexcept { ac::release(p); }
void operator delete(void *p, std::size_t, std::align_val_t) noexcept { ac::release(p); }
void operator delete[](void *p, std::size_t, std::align_val_t) noexcept { ac::release(p); }

// ------------------------------------------- access to the private assemble()

template <typename Tag, typename Tag::type member>
struct Expose
{
  friend typename Tag::type
  get(Tag)
  {
    return member;
  }
};

#define PFEM_CUT_EXPOSE_ASSEMBLE(DIM)                                                                              \
  struct MechanicsAssemble##DIM                                                                                  \
  {                                                                                                              \
    using type = double (pfem_cut::MixedMechanics<DIM>::*)(const pfem_cut::MechanicalBoundaryConditions<DIM> &,  \
                                                            const pfem_cut::NodalContribution<DIM> *, double,     \
                                                            double, bool, std::string &);                        \
    friend type get(MechanicsAssemble##DIM);                                                                     \
  };                                                                                                             \
  template struct Expose<MechanicsAssemble##DIM, &pfem_cut::MixedMechanics<DIM>::assemble>;                      \
  struct HeatAssemble##DIM                                                                                       \
  {                                                                                                              \
    using type = double (pfem_cut::HeatEquation<DIM>::*)(double, const std::vector<double> &,                    \
                                                          const pfem_cut::HeatEquation<DIM>::SourceModel *,       \
                                                          const std::vector<double> *, bool, double &, double &, \
                                                          double &);                                             \
    friend type get(HeatAssemble##DIM);                                                                          \
  };                                                                                                             \
  template struct Expose<HeatAssemble##DIM, &pfem_cut::HeatEquation<DIM>::assemble>;

PFEM_CUT_EXPOSE_ASSEMBLE(2)
PFEM_CUT_EXPOSE_ASSEMBLE(3)

using namespace pfem_cut;

namespace
{
  template <int dim>
  auto
  mechanics_assemble()
  {
    if constexpr (dim == 2)
      return get(MechanicsAssemble2());
    else
      return get(MechanicsAssemble3());
  }

  template <int dim>
  auto
  heat_assemble()
  {
    if constexpr (dim == 2)
      return get(HeatAssemble2());
    else
      return get(HeatAssemble3());
  }

  // ------------------------------------------------------------ measuring

  struct Count
  {
    /// operator new, operator delete, C allocations (malloc & co.), bytes.
    long allocations = 0, deallocations = 0, c_allocations = 0, bytes = 0;
    long total() const { return allocations + c_allocations; }
    /// Same count in every measured call.
    bool steady = true;
  };

  /// Calls f once (warm-up), then `calls` times with the counter on; the
  /// result is the largest count of one call.
  template <class F>
  Count
  measure(const char *label, F &&f, unsigned int calls = 3)
  {
    f();
    Count c;
    for (unsigned int k = 0; k < calls; ++k)
      {
        ac::allocations = ac::deallocations = ac::c_allocations = ac::bytes = 0;
        ac::tracing = k == 0 && ac::trace_filter && std::strstr(label, ac::trace_filter);
        ac::counting.store(true, std::memory_order_relaxed);
        f();
        ac::counting.store(false, std::memory_order_relaxed);
        if (ac::tracing)
          ac::print_stacks(label);
        ac::tracing = false;
        const long a = ac::allocations, d = ac::deallocations, m = ac::c_allocations, b = ac::bytes;
        if (k > 0 && (a != c.allocations || d != c.deallocations || m != c.c_allocations))
          c.steady = false;
        c.allocations   = std::max(c.allocations, a);
        c.deallocations = std::max(c.deallocations, d);
        c.c_allocations = std::max(c.c_allocations, m);
        c.bytes         = std::max(c.bytes, b);
      }
    return c;
  }

  /// The material model under test, with a count of its calls and of the
  /// calls in which the return mapping ran (ξ grew): proof that the
  /// measured assembly exercises plastic flow. The counters are plain
  /// members (single thread, see the top).
  class CountingModel : public ConstitutiveModel
  {
  public:
    explicit CountingModel(const ConstitutiveModel &m)
      : inner(m)
    {}
    void parse_parameters(ParameterHandler &) override {}
    void
    update(const StrainIncrement &inc, const MaterialState &committed, MaterialState &trial,
           StressResponse &response) const override
    {
      inner.update(inc, committed, trial, response);
      ++calls;
      if (trial.xi > committed.xi)
        ++plastic_calls;
    }
    double bulk_modulus() const override { return inner.bulk_modulus(); }
    double shear_modulus() const override { return inner.shear_modulus(); }
    SymmetricTensor<2, 3> deviatoric_stress(const MaterialState &state) const override
    {
      return inner.deviatoric_stress(state);
    }
    bool   is_plastic() const override { return inner.is_plastic(); }

    const ConstitutiveModel &inner;
    mutable unsigned long    calls = 0, plastic_calls = 0;
  };

  /// One row of the report: a routine's allocations per call on one mesh.
  struct Row
  {
    std::string name;
    Count       count;
    /// constant: must not depend on the mesh; linear: at most linear in the
    /// particles; report: printed only.
    enum Rule
    {
      constant,
      linear,
      report
    } rule;
  };

  struct SizeResult
  {
    std::string      D; ///< "2D", "3D"
    unsigned int     cells = 0, q_points = 0, vertices = 0, particles = 0;
    std::vector<Row> rows;
    /// Measures f under the label "<D> <name>" and adds its row.
    template <class F>
    void
    add(const std::string &name, Row::Rule rule, F &&f)
    {
      rows.push_back({name, measure((D + " " + name).c_str(), f), rule});
    }
  };

  const double dt = 2e-5, top_speed = 1.0;

  /// One mesh: a J2/Johnson–Cook block [0,2]×[0,1](×[0,1]) mm, clamped at
  /// y = 0 and compressed from y = 1 mm (2 % per step, so that the return
  /// mapping runs), at 400 K (thermal softening active).
  template <int dim>
  SizeResult
  run(const std::vector<unsigned int> &n, const J2Plasticity &j2)
  {
    SizeResult        out;
    out.D               = std::to_string(dim) + "D";
    const std::string D = out.D;

    std::vector<double> upper(dim, 1e-3);
    upper[0]                    = 2e-3;
    const SimplexMesh<dim> mesh = pfem_test::block<dim>(n, upper);
    Triangulation<dim>     tria;
    build_triangulation(mesh, tria);
    out.cells    = tria.n_active_cells();
    out.vertices = tria.n_vertices();

    CountingModel       model(j2);
    SolverParameters    sp;
    MixedMechanics<dim> mech(model, sp);
    mech.setup(tria);
    out.q_points = out.cells * mech.n_q_points();
    std::vector<double> temperature(tria.n_vertices(), 400.0);
    mech.set_temperature(&temperature, 400.0);

    MechanicalBoundaryConditions<dim> bc = pfem_test::clamped_compression<dim>(top_speed);

    // Step 1 committed, step 2 converged and not committed: the trial state
    // (and every assemble() below) continues the plastic flow of step 1.
    double t = 0;
    for (unsigned int s = 0; s < 2; ++s)
      {
        const NewtonReport r = mech.solve_step(t, dt, bc);
        if (!r.converged)
          {
            std::printf("FAIL %s: mechanics step %u did not converge: %s\n", D.c_str(), s + 1, r.failure.c_str());
            ++test_checks::failures;
            return out;
          }
        if (s == 0)
          {
            mech.commit();
            t += dt;
          }
      }

    // The tool: its flat flank face (rake = clearance = 0, at rest) 0.3 h
    // below the top at x_{n+1}: every top vertex penetrates it, with
    // Coulomb friction, so that detection, force law and tangent all run.
    const double   h = upper[1] / n[1];
    ToolParameters tp;
    tp.rake_angle      = 0;
    tp.clearance_angle = 0;
    tp.edge_radius     = 1e-6;
    tp.tip_position    = Point<2>(-0.5e-3, upper[1] - 2 * dt * top_speed - 0.3 * h);
    tp.velocity        = Tensor<1, 2>();
    RigidTool<dim>    tool(tp);
    ContactParameters cp;
    cp.penalty              = 1e16;
    cp.friction_coefficient = 0.3;
    PenaltyContact<dim> contact(tool, cp);

    const auto assemble = mechanics_assemble<dim>();
    bool       assembled = true;
    // The same iterate with a dead traction on the free end x = 2 mm and a
    // body force: the face loop of assemble() runs too.
    MechanicalBoundaryConditions<dim> bc_traction = bc;
    Tensor<1, dim>                    traction;
    traction[0]                = -1e8;
    bc_traction.traction[1]    = traction;
    bc_traction.body_force[1]  = -7.8e4;
    auto add_assembly = [&](const std::string &name, const MechanicalBoundaryConditions<dim> &b,
                            const NodalContribution<dim> *c, bool with_matrix) {
      const unsigned long calls0 = model.calls, plastic0 = model.plastic_calls;
      std::string         failure;
      out.add("MixedMechanics::assemble " + name, Row::constant,
              [&]() { (mech.*assemble)(b, c, t, dt, with_matrix, failure); });
      assembled = assembled && failure.empty();
      // Per call: 1 warm-up + 3 measured.
      const unsigned long calls = (model.calls - calls0) / 4, plastic = (model.plastic_calls - plastic0) / 4;
      std::printf("  [%s, %u cells] %s: %lu material updates per call, %lu with plastic flow%s\n", D.c_str(),
                  out.cells, name.c_str(), calls, plastic,
                  c ? (", " + std::to_string(contact.record().n_active) + " vertices in contact").c_str() : "");
      if (calls != out.q_points || plastic == 0 || (c && contact.record().n_active == 0))
        {
          std::printf("FAIL %s%s: expected %u material updates with plastic flow (and contact)\n", D.c_str(),
                      name.c_str(), out.q_points);
          ++test_checks::failures;
        }
    };
    add_assembly("residual", bc, nullptr, false);
    add_assembly("tangent", bc, nullptr, true);
    add_assembly("residual + contact", bc, &contact, false);
    add_assembly("tangent + contact", bc, &contact, true);
    add_assembly("tangent + traction", bc_traction, nullptr, true);
    if (!assembled)
      {
        std::printf("FAIL %s: an assembly reported a failure\n", D.c_str());
        ++test_checks::failures;
      }

    // A whole Newton solve of the step (linear solver included): printed.
    {
      NewtonReport r;
      out.add("MixedMechanics::solve_step", Row::report, [&]() { r = mech.solve_step(t, dt, bc); });
      std::printf("  [%s, %u cells] solve_step: %u Newton iterations, %u line-search cuts\n", D.c_str(), out.cells,
                  r.iterations, r.line_search_cuts);
    }
    mech.solve_step(t, dt, bc);
    mech.commit();

    // Heat equation on the deformed mesh, with the plastic heat of the step.
    {
      const std::vector<double> source = heat_source_from_states(mech.states(), 0.9);
      std::vector<double>       jacobian(mech.states().size());
      for (std::size_t k = 0; k < jacobian.size(); ++k)
        jacobian[k] = mech.states()[k].J;
      // Volume terms (consistent capacity, source per point); lumped
      // capacity with a θ-dependent source model; boundary faces (Dirichlet
      // on y = 0, flux on x = 0, convection on the top).
      ThermalParameters volume_only, lumped, with_faces;
      lumped.lumped_capacity               = true;
      with_faces.prescribed_temperature[2] = 293.15;
      with_faces.prescribed_flux[0]        = -1e6;
      with_faces.convection[3]             = Convection{1e4, 293.15};
      const typename HeatEquation<dim>::SourceModel source_model = [&](std::size_t k, double theta, double &d_theta) {
        d_theta = -source[k] / 1500.0;
        return source[k] * (1.0 - (theta - 293.15) / 1500.0);
      };
      const auto assemble_heat = heat_assemble<dim>();
      for (const ThermalParameters *p : {&volume_only, &lumped, &with_faces})
        {
          HeatEquation<dim> heat(*p);
          heat.setup(tria);
          std::vector<double> T = temperature;
          heat.solve(dt, source, T, &jacobian); // sets θ, θ_n
          const std::string what = p == &volume_only ? "volume" : p == &lumped ? "lumped, source model" : "faces";
          for (const bool with_matrix : {false, true})
            {
              const typename HeatEquation<dim>::SourceModel *sm = p == &lumped ? &source_model : nullptr;
              double generated, lost, round_off;
              out.add(std::string("HeatEquation::assemble ") + what + (with_matrix ? ", tangent" : ", residual"),
                      Row::constant, [&]() {
                        (heat.*assemble_heat)(dt, source, sm, &jacobian, with_matrix, generated, lost, round_off);
                      });
            }
        }
    }

    // PFEM: smoothing to the particles, remesh, interpolation back.
    ParticleCloud<dim> cloud = make_particle_cloud(mesh);
    update_positions(cloud, tria);
    const Quadrature<dim> &quadrature = mech.get_quadrature();
    out.add("transfer::smooth_to_vertices", Row::constant,
            [&]() { transfer::smooth_to_vertices(tria, quadrature, mech.states(), j2, cloud); });
    double measure_before = 0;
    for (const auto &cell : tria.active_cell_iterators())
      measure_before += cell->measure();
    const Remesher<dim> remesher{RemeshParameters()};
    RemeshResult<dim>   remeshed;
    out.add("Remesher::remesh", Row::linear, [&]() {
      remeshed = remesher.remesh(cloud, measure_before, 1, transfer::plastic_power_field(cloud));
    });
    out.particles = cloud.size();
    if (!remeshed.report.success)
      {
        std::printf("FAIL %s: remesh failed: %s\n", D.c_str(), remeshed.report.message.c_str());
        ++test_checks::failures;
        return out;
      }
    std::printf("  [%s, %u cells] remesh: %s\n", D.c_str(), out.cells, remeshed.report.summary().c_str());
    Triangulation<dim> new_tria;
    build_triangulation(remeshed.mesh, new_tria);
    std::vector<MaterialState> new_states;
    out.add("transfer::interpolate_to_quadrature", Row::constant,
            [&]() { transfer::interpolate_to_quadrature(new_tria, quadrature, remeshed.cloud, j2, new_states); });
    return out;
  }

  // ------------------------------------------------------- material point

  /// 1000 updates of one kind, from `committed`.
  Count
  measure_updates(const std::string &label, const ConstitutiveModel &model, const StrainIncrement &inc,
                  const MaterialState &committed, bool expect_flow)
  {
    MaterialState  trial;
    StressResponse response;
    double         sink = 0;
    const Count    c    = measure(label.c_str(), [&]() {
      for (unsigned int k = 0; k < 1000; ++k)
        {
          model.update(inc, committed, trial, response);
          sink += response.tau_dev[0][0];
        }
    });
    const bool flowed = trial.xi > committed.xi;
    if (flowed != expect_flow || !std::isfinite(sink))
      {
        std::printf("FAIL %s: return mapping %s\n", label.c_str(), flowed ? "ran unexpectedly" : "did not run");
        ++test_checks::failures;
      }
    return c;
  }

  void
  check_material_point(const J2Plasticity &j2)
  {
    NeoHooke neo_hooke;
    // Uniaxial 2 % stretch with lateral contraction, and a small one.
    auto increment = [](double e, double dt, double theta) {
      StrainIncrement inc;
      inc.f       = unit_symmetric_tensor<3>();
      inc.f[1][1] = 1 + e;
      inc.f[0][0] = inc.f[2][2] = 1 - 0.3 * e;
      inc.f[0][1]               = 0.2 * e;
      inc.dt                    = dt;
      inc.temperature           = theta;
      return inc;
    };
    MaterialState virgin, hardened;
    hardened.xi      = 0.3;
    hardened.xi_rate = 1e4;
    struct Case
    {
      std::string            name;
      const ConstitutiveModel *model;
      StrainIncrement        inc;
      const MaterialState   *state;
      bool                   flow;
    };
    const std::vector<Case> cases = {
      {"J2Plasticity::update, elastic", &j2, increment(1e-4, 1e-5, 293.15), &virgin, false},
      {"J2Plasticity::update, return mapping", &j2, increment(0.02, 2e-5, 293.15), &virgin, true},
      {"J2Plasticity::update, return mapping, 900 K, rate 1e5/s", &j2, increment(0.02, 2e-7, 900.0), &hardened, true},
      {"NeoHooke::update", &neo_hooke, increment(0.02, 2e-5, 293.15), &virgin, false}};
    std::printf("\nMaterial point (1000 calls per measurement):\n");
    for (const Case &k : cases)
      {
        const Count c = measure_updates(k.name, *k.model, k.inc, *k.state, k.flow);
        std::printf("  %-64s %ld operator new, %ld C allocations\n", k.name.c_str(), c.allocations, c.c_allocations);
        test_checks::check(c.total() == 0, k.name + ": 0 allocations", double(c.total()), 0, 0);
        if (c.total() != 0)
          std::printf("  -> %s allocates (run with HOT_LOOP_ALLOCATIONS_TRACE=\"%s\" for the call stacks)\n",
                      k.name.c_str(), k.name.c_str());
      }
  }

  // ------------------------------------------------------------ comparing

  template <int dim>
  void
  compare(const SizeResult &a, const SizeResult &b)
  {
    std::printf("\n%uD: allocations per call [operator new + C allocations (operator delete calls, bytes)]\n"
                "    on %u cells / %u quadrature points / %u particles, and on %u / %u / %u:\n",
                dim, a.cells, a.q_points, a.particles, b.cells, b.q_points, b.particles);
    auto cell = [](const Count &c) {
      char buffer[96];
      std::snprintf(buffer, sizeof(buffer), "%6ld + %4ld (%6ld, %9ld)%s", c.allocations, c.c_allocations,
                    c.deallocations, c.bytes, c.steady ? " " : "*");
      return std::string(buffer);
    };
    bool unsteady = false;
    for (std::size_t i = 0; i < a.rows.size() && i < b.rows.size(); ++i)
      {
        static const char *rule[] = {"=", "lin", ""};
        std::printf("  %-54s %-3s %s  %s\n", a.rows[i].name.c_str(), rule[a.rows[i].rule],
                    cell(a.rows[i].count).c_str(), cell(b.rows[i].count).c_str());
        unsteady = unsteady || !a.rows[i].count.steady || !b.rows[i].count.steady;
      }
    std::printf("  (rule: '=' same count for both meshes, 'lin' at most linear in the particles, none: printed "
                "only)\n");
    if (unsteady)
      std::printf("  (* the count differed between the measured calls; the largest is shown)\n");
    for (std::size_t i = 0; i < a.rows.size() && i < b.rows.size(); ++i)
      {
        const Row        &ra = a.rows[i], &rb = b.rows[i];
        const std::string what = std::to_string(dim) + "D " + ra.name;
        const double      na = ra.count.total(), nb = rb.count.total();
        if (ra.rule == Row::constant)
          {
            const bool ok = ra.count.allocations == rb.count.allocations &&
                            ra.count.c_allocations == rb.count.c_allocations && ra.count.steady &&
                            rb.count.steady;
            test_checks::check(ok, what + ": same count for both meshes", nb, na, 0);
            if (!ok)
              std::printf("  -> %s allocates %ld + %ld times per call on %u cells but %ld + %ld times on %u "
                          "cells%s: something allocates per cell, face or quadrature point (run with "
                          "HOT_LOOP_ALLOCATIONS_TRACE=\"%s\" for the call stacks)\n",
                          what.c_str(), rb.count.allocations, rb.count.c_allocations, b.cells,
                          ra.count.allocations, ra.count.c_allocations, a.cells,
                          ra.count.steady && rb.count.steady ? "" : " (or differently from call to call)",
                          what.c_str());
          }
        else if (ra.rule == Row::linear)
          {
            // At most linear: per particle, the larger mesh may not need
            // more than 25 % more allocations than the smaller one.
            const double per_a = na / a.particles, per_b = nb / b.particles;
            const bool   ok    = per_b <= 1.25 * per_a + 1e-12;
            test_checks::check(ok, what + ": allocations per particle (at most linear)", per_b, per_a, 0.25);
            if (!ok)
              std::printf("  -> %s: %.3f allocations per particle on %u particles, %.3f on %u: faster than "
                          "linear\n",
                          what.c_str(), per_b, b.particles, per_a, a.particles);
          }
      }
  }
} // namespace

int
main(int argc, char **argv)
{
  // One thread (see the top): also MultithreadInfo::set_thread_limit(1).
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  dealii::MultithreadInfo::set_thread_limit(1);
  ac::trace_filter = std::getenv("HOT_LOOP_ALLOCATIONS_TRACE");

  // The counter must see the library's allocations: a std::vector made in
  // this executable and one made inside the library both count.
  {
    const std::vector<MaterialState> states(10);
    const Count                      c = measure("self-test", [&]() {
      // A std::vector made inside libpfem_cut_core (operator new) and a
      // deal.II Vector (AlignedVector: posix_memalign inside libdeal_II).
      const std::vector<double> d = heat_source_from_states(states, 0.9);
      dealii::Vector<double>    w(10);
      w(3) = d[3] + 1;
      if (w(3) != 1)
        std::abort();
    });
    test_checks::check(c.allocations >= 1, "self-test: the replaced operator new counts", c.allocations, 1, 0);
    test_checks::check(c.c_allocations >= 1, "self-test: the interposed posix_memalign counts", c.c_allocations, 1, 0);
  }

  ElasticConstants                e;
  JohnsonCookHardening::Constants jc{860e6, 683e6, 0.47, 0.035, 1.0, 1.0, 293.15, 1793.0};
  const J2Plasticity              j2(e, std::make_unique<JohnsonCookHardening>(jc));
  check_material_point(j2);

  std::printf("\n2D (N cells and 4N cells):\n");
  const SizeResult a2 = run<2>({12, 6}, j2), b2 = run<2>({24, 12}, j2);
  compare<2>(a2, b2);
  std::printf("\n3D (N cells and 4N cells):\n");
  const SizeResult a3 = run<3>({6, 3, 3}, j2), b3 = run<3>({12, 6, 3}, j2);
  compare<3>(a3, b3);
  return test_checks::finish();
}
