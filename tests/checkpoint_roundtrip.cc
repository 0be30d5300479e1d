// A checkpoint file gives back the state it was written from bit for bit
// (output/checkpoint.h): a made-up 2D state with every member set is written,
// read and compared; write_checkpoint keeps the two newest files and leaves
// no .tmp file; rebuild_triangulation keeps the stored cell order.
#include <deal.II/base/mpi.h>

#include <pfem_cut/output/checkpoint.h>

#include "test_checks.h"

#include <cstring>
#include <filesystem>

using namespace pfem_cut;
using test_checks::check;

namespace
{
  namespace fs = std::filesystem;

  /// Two triangles of the unit square, cells in the order (1, 0) of a
  /// Morton sort would not give, and a state with every member set.
  CheckpointState<2>
  made_up_state(unsigned int step)
  {
    test_checks::PseudoRandom random(17 + step);
    CheckpointState<2>        s;
    s.parameters = "set Dimension = 2\n# a comment with \"quotes\"\n";
    s.step       = step;
    s.time       = 1.0 / 3.0 + random();
    s.last_dt    = random();
    s.next_dt    = random();
    s.totals     = RunTotals{step, 111, 2, 3, 4, 6, 5.5};
    s.mesh.vertices = {Point<2>(0, 0), Point<2>(1, 0), Point<2>(1, 1), Point<2>(0, 1 + 1e-17 * random())};
    s.mesh.cells    = {{{0, 2, 3}}, {{0, 1, 2}}};
    s.mesh.boundary_faces = {{{{0, 1}}, 0}, {{{1, 2}}, 1}, {{{2, 3}}, 2}, {{{3, 0}}, 3}};
    s.states.resize(6);
    for (MaterialState &m : s.states)
      {
        for (unsigned int k = 0; k < 6; ++k)
          m.be_bar.access_raw_entry(k) = random();
        m.J = random(), m.xi = random(), m.xi_rate = random(), m.yield_stress = random();
        for (double &h : m.history)
          h = random();
      }
    for (unsigned int k = 0; k < 6; ++k)
      s.yield_memos.push_back({random(), random(), random(), random()});
    s.particles = ParticleCloud<2>({"ux", "uy", "T"});
    s.particles.resize(4);
    s.particles.positions = s.mesh.vertices;
    for (double &v : s.particles.values)
      v = random();
    s.particles.boundary_tags = {1, 3, 0xF000000000000001ULL, 8};
    s.bodies          = 2;
    s.pfem_statistics = PfemStatistics{7, 1, 20, 19, 3, 1, 0.25, -0.0125, {{0.1, 0.2, 0.3}}};
    s.previous_dt     = random();
    s.layout_predictions = {{9, 1}};
    s.mechanics_seconds  = {{1.5, 2.5, 0.5}};
    s.heat_solves        = {{12, 3}};
    s.force_history      = {{{random(), random(), random()}}, {{random(), random(), random()}}};
    s.max_penetration    = random();
    s.forces_bytes       = 123456789012ULL;
    s.statistics_bytes   = 42;
    s.snapshot_series    = "22 serialization::archive 17 0 0 1 0 0";
    return s;
  }

  bool
  same_bits(const void *a, const void *b, std::size_t n)
  {
    return std::memcmp(a, b, n) == 0;
  }

  void
  compare(const CheckpointState<2> &a, const CheckpointState<2> &b)
  {
    check(a.parameters == b.parameters, "parameter text", b.parameters.size(), a.parameters.size(), 0);
    check(a.step == b.step && same_bits(&a.time, &b.time, 8) && same_bits(&a.last_dt, &b.last_dt, 8) &&
            same_bits(&a.next_dt, &b.next_dt, 8) && same_bits(&a.previous_dt, &b.previous_dt, 8),
          "step, time, Δt's", b.time, a.time, 0);
    check(a.totals.newton_iterations == b.totals.newton_iterations && a.totals.cut_backs == b.totals.cut_backs &&
            a.totals.line_search_cuts == b.totals.line_search_cuts &&
            a.totals.extra_assemblies == b.totals.extra_assemblies &&
            a.totals.predictor_resets == b.totals.predictor_resets && a.totals.wall_seconds == b.totals.wall_seconds,
          "run totals", b.totals.newton_iterations, a.totals.newton_iterations, 0);
    bool mesh = a.mesh.vertices.size() == b.mesh.vertices.size() && a.mesh.cells == b.mesh.cells &&
                a.mesh.boundary_faces.size() == b.mesh.boundary_faces.size();
    for (std::size_t v = 0; mesh && v < a.mesh.vertices.size(); ++v)
      mesh = same_bits(&a.mesh.vertices[v], &b.mesh.vertices[v], sizeof(Point<2>));
    for (std::size_t f = 0; mesh && f < a.mesh.boundary_faces.size(); ++f)
      mesh = a.mesh.boundary_faces[f].vertices == b.mesh.boundary_faces[f].vertices &&
             a.mesh.boundary_faces[f].id == b.mesh.boundary_faces[f].id;
    check(mesh, "mesh: vertices, cells, boundary faces", b.mesh.cells.size(), a.mesh.cells.size(), 0);
    check(a.states.size() == b.states.size() &&
            same_bits(a.states.data(), b.states.data(), a.states.size() * sizeof(MaterialState)),
          "material states (every member)", b.states.size(), a.states.size(), 0);
    check(a.yield_memos.size() == b.yield_memos.size() &&
            same_bits(a.yield_memos.data(), b.yield_memos.data(), a.yield_memos.size() * sizeof(StaticYieldMemo)),
          "yield memos", b.yield_memos.size(), a.yield_memos.size(), 0);
    check(a.particles.field_names() == b.particles.field_names() && a.particles.values == b.particles.values &&
            a.particles.boundary_tags == b.particles.boundary_tags,
          "particle fields and 64-bit boundary tags", b.particles.size(), a.particles.size(), 0);
    const PfemStatistics &p = a.pfem_statistics, &q = b.pfem_statistics;
    check(a.bodies == b.bodies && p.remeshes == q.remeshes && p.remeshes_undone == q.remeshes_undone &&
            p.particles_inserted == q.particles_inserted && p.particles_removed == q.particles_removed &&
            p.particles_inserted_preserving == q.particles_inserted_preserving &&
            p.bodies_merged == q.bodies_merged && p.max_measure_change == q.max_measure_change &&
            p.measure_change_sum == q.measure_change_sum &&
            p.seconds == q.seconds,
          "PFEM statistics and bodies", q.remeshes, p.remeshes, 0);
    check(a.layout_predictions == b.layout_predictions && a.mechanics_seconds == b.mechanics_seconds &&
            a.heat_solves == b.heat_solves,
          "module counters", b.heat_solves[0], a.heat_solves[0], 0);
    check(a.force_history == b.force_history && a.max_penetration == b.max_penetration &&
            a.forces_bytes == b.forces_bytes && a.statistics_bytes == b.statistics_bytes &&
            a.snapshot_series == b.snapshot_series,
          "force history, CSV lengths, snapshot series", double(b.forces_bytes), double(a.forces_bytes), 0);
  }

  void
  check_cell_order(const CheckpointState<2> &s)
  {
    Triangulation<2> tria;
    rebuild_triangulation(s.mesh, tria);
    bool same = true;
    for (const auto &cell : tria.active_cell_iterators())
      for (unsigned int k = 0; k < 3; ++k)
        same = same && cell->vertex_index(k) == s.mesh.cells[cell->active_cell_index()][k];
    unsigned int id_sum = 0;
    for (const auto &face : tria.active_face_iterators())
      if (face->at_boundary())
        id_sum += face->boundary_id();
    check(same && id_sum == 6, "rebuild_triangulation: stored cell order, boundary ids", id_sum, 6, 0);
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  const fs::path                   dir = "checkpoint_roundtrip";
  fs::remove_all(dir);
  fs::create_directories(dir);

  const CheckpointState<2> written = made_up_state(12);
  const fs::path           file    = write_checkpoint(written, dir);
  check(file.filename() == "checkpoint-00012.h5", "file name " + file.filename().string(), 0, 0, 0);
  compare(written, read_checkpoint<2>(file));
  const CheckpointHeader header = read_checkpoint_header(file);
  check(header.dimension == 2 && header.step == 12 && header.parameters == written.parameters,
        "header: dimension, step, parameters", header.step, 12, 0);
  bool refused = false;
  try
    {
      read_checkpoint<3>(file);
    }
  catch (const std::exception &)
    {
      refused = true;
    }
  check(refused, "a 2D checkpoint is refused by a 3D run", refused, 1, 0);

  for (const unsigned int step : {16u, 20u})
    write_checkpoint(made_up_state(step), dir);
  const std::vector<fs::path> kept = checkpoints_in(dir);
  unsigned int                files = 0;
  for (const auto &entry : fs::directory_iterator(dir))
    files += entry.is_regular_file();
  check(kept.size() == 2 && kept[0].filename() == "checkpoint-00020.h5" &&
          kept[1].filename() == "checkpoint-00016.h5" && files == 2,
        "the two newest kept, no .tmp left", files, 2, 0);

  check_cell_order(written);
  return test_checks::finish();
}
