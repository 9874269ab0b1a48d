#include "memtube/run_config.hpp"

#include <unistd.h>

#include "memtube/sampler_settings.hpp"

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "memtube/excess_area_calibration.hpp"
#include "memtube/sampler_settings.hpp"

namespace memtube {

namespace {

std::string describe(const toml::node& node) {
  std::ostringstream out;
  if (node.is_string()) {
    out << '"' << *node.value<std::string>() << '"';
  } else if (node.is_array() || node.is_table()) {
    out << (node.is_array() ? "an array" : "a table");
  } else if (node.is_integer()) {
    out << *node.value<std::int64_t>();
  } else if (node.is_floating_point()) {
    out << *node.value<double>();
  } else if (node.is_boolean()) {
    out << (*node.value<bool>() ? "true" : "false");
  } else {
    out << "a date or time";
  }
  return out.str();
}

[[noreturn]] void fail(const std::string& key, const std::string& value, const std::string& allowed) {
  throw ConfigError(key + " = " + value + ": " + allowed);
}

// One [section] of the file: reads keys, remembers which were read, and rejects the rest.
class Section {
 public:
  Section(const toml::table* table, std::string name) : table_(table), name_(std::move(name)) {}

  std::string key(const std::string& k) const { return name_ + "." + k; }
  const toml::node* find(const std::string& k) {
    known_.insert(k);
    return table_ ? table_->get(k) : nullptr;
  }

  double real(const std::string& k, double fallback) {
    const toml::node* node = find(k);
    return node ? as_real(*node, key(k)) : fallback;
  }
  std::int64_t integer(const std::string& k, std::int64_t fallback) {
    const toml::node* node = find(k);
    return node ? as_integer(*node, key(k)) : fallback;
  }
  // An integer key held in an int: read as 64 bits and refused when it does not fit, before any
  // range check (a cut to 32 bits would turn 4294967312 into 16).
  int small_integer(const std::string& k, int fallback) {
    const toml::node* node = find(k);
    if (!node) return fallback;
    const std::int64_t v = as_integer(*node, key(k));
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
      fail(key(k), std::to_string(v), "out of range (an integer of at most 2147483647)");
    return static_cast<int>(v);
  }
  bool boolean(const std::string& k, bool fallback) {
    const toml::node* node = find(k);
    if (!node) return fallback;
    if (!node->is_boolean()) fail(key(k), describe(*node), "expected true or false");
    return *node->value<bool>();
  }
  std::string string(const std::string& k, const std::string& fallback) {
    const toml::node* node = find(k);
    if (!node) return fallback;
    if (!node->is_string()) fail(key(k), describe(*node), "expected a string");
    return *node->value<std::string>();
  }
  // A number or a non-empty array of numbers.
  std::vector<Real> reals(const std::string& k, const std::vector<Real>& fallback) {
    const toml::node* node = find(k);
    if (!node) return fallback;
    std::vector<Real> out;
    for_each_element(*node, key(k),
                     [&](const toml::node& e, const std::string& name) { out.push_back(as_real(e, name)); });
    return out;
  }
  std::vector<int> integers(const std::string& k, const std::vector<int>& fallback) {
    const toml::node* node = find(k);
    if (!node) return fallback;
    std::vector<int> out;
    for_each_element(*node, key(k), [&](const toml::node& e, const std::string& name) {
      const std::int64_t v = as_integer(e, name);
      if (v < 0 || v > 1000000) fail(name, std::to_string(v), "allowed range [0, 1000000]");
      out.push_back(static_cast<int>(v));
    });
    return out;
  }

  void reject_unknown_keys() const {
    if (!table_) return;
    for (auto&& [k, node] : *table_) {
      if (!known_.count(std::string(k.str()))) {
        std::string allowed;
        for (const auto& name : known_) allowed += (allowed.empty() ? "" : ", ") + name;
        throw ConfigError("unknown key " + key(std::string(k.str())) + " (keys of [" + name_ +
                          "]: " + allowed + ")");
      }
    }
  }

 private:
  static double as_real(const toml::node& node, const std::string& name) {
    if (node.is_array()) fail(name, describe(node), "expected one number (this key takes no list)");
    if (node.is_integer()) return static_cast<double>(*node.value<std::int64_t>());
    if (!node.is_floating_point()) fail(name, describe(node), "expected a number");
    const double v = *node.value<double>();
    if (!std::isfinite(v)) fail(name, describe(node), "expected a finite number");
    return v;
  }
  static std::int64_t as_integer(const toml::node& node, const std::string& name) {
    if (node.is_array()) fail(name, describe(node), "expected one integer (this key takes no list)");
    if (!node.is_integer()) fail(name, describe(node), "expected an integer");
    return *node.value<std::int64_t>();
  }
  template <class F>
  static void for_each_element(const toml::node& node, const std::string& name, F&& f) {
    if (const toml::array* array = node.as_array()) {
      if (array->empty()) fail(name, "[]", "expected a value or a non-empty list");
      for (std::size_t i = 0; i < array->size(); ++i) f(*array->get(i), name + "[" + std::to_string(i) + "]");
    } else {
      f(node, name);
    }
  }

  const toml::table* table_;
  std::string name_;
  std::set<std::string> known_;
};

template <class T>
void check_range(const std::string& key, T value, T low, T high, const std::string& range_text) {
  if (!(value >= low && value <= high)) {
    std::ostringstream v;
    v << value;
    fail(key, v.str(), "allowed range " + range_text);
  }
}

template <class T>
void check_each(const std::string& key, const std::vector<T>& values, T low, T high,
                const std::string& range) {
  for (std::size_t i = 0; i < values.size(); ++i)
    check_range(key + (values.size() > 1 ? "[" + std::to_string(i) + "]" : ""), values[i], low, high, range);
}

constexpr Real kSqrt3 = 1.7320508075688772;

std::string text_of(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

void validate_insertion(RunConfig& c, bool has_windows, bool has_lambdas, bool has_staged_keys) {
  InsertionConfig& s = c.insertion;
  if (s.method != "widom" && s.method != "staged" && s.method != "both")
    fail("insertion.method", "\"" + s.method + "\"", "one of \"widom\", \"staged\", \"both\"");
  if (!s.staged()) {
    if (has_staged_keys)
      throw ConfigError(
          "[insertion]: windows, lambdas, interval, exchange_interval, teleports and pilot_steps "
          "apply to method = \"staged\" or \"both\" (method is \"widom\")");
    return;
  }
  if (has_lambdas) {
    if (has_windows && s.windows != static_cast<int>(s.lambdas.size()))
      fail(
          "insertion.windows", std::to_string(s.windows),
          "disagrees with the " + std::to_string(s.lambdas.size()) + " insertion.lambdas (give one of them)");
    s.windows = static_cast<int>(s.lambdas.size());
    if (s.lambdas.size() < 2) fail("insertion.lambdas", "one value", "at least two couplings, 0 and 1");
    if (s.lambdas.front() != 0 || s.lambdas.back() != 1)
      fail("insertion.lambdas",
           "[" + text_of(s.lambdas.front()) + ", ..., " + text_of(s.lambdas.back()) + "]",
           "must start at 0 and end at 1");
    for (std::size_t k = 1; k < s.lambdas.size(); ++k)
      if (!(s.lambdas[k] > s.lambdas[k - 1]))
        fail("insertion.lambdas[" + std::to_string(k) + "]", text_of(s.lambdas[k]),
             "must exceed insertion.lambdas[" + std::to_string(k - 1) + "] (the couplings increase)");
  }
  check_range("insertion.windows", s.windows, 2, 256, "[2, 256]");
  check_range("insertion.interval", s.interval, 1, 1 << 30, "[1, 2^30] steps");
  check_range("insertion.exchange_interval", s.exchange_interval, 1, 1 << 30, "[1, 2^30] steps");
  check_range("insertion.teleports", s.teleports, 0.0, 100.0, "[0, 100] attempts per step");
  const std::int64_t equilibration = equilibration_steps(c);
  if (s.pilot_steps != 0 &&
      !(s.pilot_steps >= 2 * std::int64_t(s.interval) && s.pilot_steps <= equilibration))
    fail("insertion.pilot_steps", std::to_string(s.pilot_steps),
         "0 (no pilot) or [2 * insertion.interval, equilibration steps = " + std::to_string(equilibration) +
             "]: the pilot is part of equilibration");
  if (has_lambdas && s.pilot_steps > 0)
    throw ConfigError("[insertion]: give lambdas by hand or pilot_steps, not both");
  const int vertices = c.membrane.nx * c.membrane.ny;
  for (int count : c.proteins.count)
    if (count + 1 > vertices)
      fail("proteins.count", std::to_string(count),
           "leaves no free vertex for the staged-insertion test field");
  const std::int64_t ladders = static_cast<std::int64_t>(c.run.replicas) * s.windows;
  if (ladders > (1 << 20))
    fail("insertion.windows", std::to_string(s.windows),
         "run.replicas x windows = " + std::to_string(ladders) + " replicas per point exceeds 2^20");
}

}  // namespace

std::vector<double> InsertionConfig::initial_lambdas() const {
  if (!lambdas.empty()) return {lambdas.begin(), lambdas.end()};
  std::vector<double> out;
  for (int k = 0; k < windows; ++k) out.push_back(static_cast<double>(k) / (windows - 1));
  return out;
}

Real ProteinConfig::cutoff_for(Real epsilon2) const {
  return cutoff_auto ? 4.3 * std::sqrt(epsilon2) : cutoff;
}

namespace {

// What the checks need to know about the keys themselves (not only their values).
struct GivenKeys {
  bool has_link = false, has_box_keys = false, has_windows = false, has_lambdas = false,
       has_staged_keys = false;
  std::int64_t seed = 0;  // range-checked before it becomes unsigned
};

// Each section's keys into the config (unknown keys refused); the ranges are checked afterwards,
// in section order, by the check_* functions.
void read_membrane(const toml::table* table, RunConfig& c, GivenKeys& given) {
  Section membrane(table, "membrane");
  c.membrane.nx = membrane.small_integer("nx", c.membrane.nx);
  c.membrane.ny = membrane.small_integer("ny", c.membrane.ny);
  given.has_link = membrane.find("link_length") != nullptr;
  c.membrane.link_length = membrane.reals("link_length", c.membrane.link_length);
  c.membrane.excess_area = membrane.reals("excess_area", {});
  c.membrane.frame_tension = membrane.reals("frame_tension", {});
  c.membrane.kappa = membrane.reals("kappa", c.membrane.kappa);
  c.membrane.sigma_bare = membrane.reals("sigma_bare", c.membrane.sigma_bare);
  c.membrane.initial_noise = membrane.real("initial_noise", c.membrane.initial_noise);
  membrane.reject_unknown_keys();
}

void read_proteins(const toml::table* table, RunConfig& c) {
  Section proteins(table, "proteins");
  c.proteins.c0 = proteins.reals("c0", c.proteins.c0);
  c.proteins.epsilon2 = proteins.reals("epsilon2", c.proteins.epsilon2);
  c.proteins.count = proteins.integers("count", c.proteins.count);
  if (const toml::node* cutoff = proteins.find("cutoff"); cutoff && cutoff->is_string()) {
    if (*cutoff->value<std::string>() != "auto")
      fail("proteins.cutoff", describe(*cutoff), "a number (0 = exact, [1, 1000] a0) or \"auto\"");
    c.proteins.cutoff_auto = true;
  } else {
    c.proteins.cutoff = proteins.real("cutoff", c.proteins.cutoff);
  }
  proteins.reject_unknown_keys();
}

void read_run(const toml::table* table, RunConfig& c, GivenKeys& given) {
  Section run(table, "run");
  c.run.steps = run.integer("steps", c.run.steps);
  c.run.equilibration_fraction = run.real("equilibration_fraction", c.run.equilibration_fraction);
  given.seed = run.integer("seed", static_cast<std::int64_t>(c.run.seed));
  c.run.replicas = run.small_integer("replicas", c.run.replicas);
  c.run.tune_vertex_step = run.boolean("tune_vertex_step", c.run.tune_vertex_step);
  c.run.vertex_step = run.real("vertex_step", c.run.vertex_step);
  // Range-checked before narrowing, so that 2^32 + 1 is not read as 1.
  const std::int64_t undulation_moves = run.integer("undulation_moves", c.run.undulation_moves);
  check_range<std::int64_t>("run.undulation_moves", undulation_moves, 0, 100, "[0, 100] per step");
  c.run.undulation_moves = static_cast<int>(undulation_moves);
  const std::int64_t undulation_max_mode = run.integer("undulation_max_mode", c.run.undulation_max_mode);
  check_range<std::int64_t>("run.undulation_max_mode", undulation_max_mode, 1, 64, "[1, 64]");
  c.run.undulation_max_mode = static_cast<int>(undulation_max_mode);
  c.run.undulation_amplitude = run.real("undulation_amplitude", c.run.undulation_amplitude);
  const std::int64_t bump_moves = run.integer("bump_moves", c.run.bump_moves);
  check_range<std::int64_t>("run.bump_moves", bump_moves, 0, 100, "[0, 100] per step");
  c.run.bump_moves = static_cast<int>(bump_moves);
  c.run.bump_radius = run.real("bump_radius", c.run.bump_radius);
  c.run.bump_amplitude = run.real("bump_amplitude", c.run.bump_amplitude);
  c.run.energy_check_interval = run.small_integer("energy_check_interval", c.run.energy_check_interval);
  given.has_box_keys = run.find("box_moves") || run.find("box_step") || run.find("tune_box_step");
  const std::int64_t box_moves = run.integer("box_moves", c.membrane.by_frame_tension() ? 10 : 0);
  check_range<std::int64_t>(
      "run.box_moves", box_moves, c.membrane.by_frame_tension() ? 1 : 0, 1000,
      c.membrane.by_frame_tension() ? "[1, 1000] per step" : "0 without membrane.frame_tension");
  c.run.box_moves = static_cast<int>(box_moves);
  c.run.box_step = run.real("box_step", c.run.box_step);
  c.run.tune_box_step = run.boolean("tune_box_step", c.run.tune_box_step);
  if (const toml::node* cells = run.find("max_cells_per_axis"); cells && cells->is_string()) {
    if (*cells->value<std::string>() != "auto")
      fail("run.max_cells_per_axis", describe(*cells), "\"auto\", 0 or an even number");
    c.run.max_cells_per_axis = kAutoCells;
  } else {
    const std::int64_t cells_given = run.integer("max_cells_per_axis", 2);
    if (run.find("max_cells_per_axis")) {
      if (cells_given < 0 || cells_given > 4096 || cells_given % 2 != 0)
        fail("run.max_cells_per_axis", std::to_string(cells_given), "\"auto\", 0 or an even number");
      c.run.max_cells_per_axis = static_cast<int>(cells_given);
    }
  }
  run.reject_unknown_keys();
}

void read_widom(const toml::table* table, RunConfig& c) {
  Section widom(table, "widom");
  c.widom.interval = widom.small_integer("interval", c.widom.interval);
  c.widom.insertions = widom.small_integer("insertions", c.widom.insertions);
  c.widom.curvature_cut = widom.real("curvature_cut", c.widom.curvature_cut);
  c.widom.histogram_bins = widom.small_integer("histogram_bins", c.widom.histogram_bins);
  c.widom.histogram_min = widom.real("histogram_min", c.widom.histogram_min);
  c.widom.histogram_max = widom.real("histogram_max", c.widom.histogram_max);
  c.widom.block_samples = widom.small_integer("block_samples", c.widom.block_samples);
  widom.reject_unknown_keys();
}

void read_insertion(const toml::table* table, RunConfig& c, GivenKeys& given) {
  Section insertion(table, "insertion");
  c.insertion.method = insertion.string("method", c.insertion.method);
  given.has_windows = insertion.find("windows") != nullptr;
  given.has_lambdas = insertion.find("lambdas") != nullptr;
  c.insertion.windows = insertion.small_integer("windows", c.insertion.windows);
  c.insertion.lambdas = insertion.reals("lambdas", {});
  c.insertion.interval = insertion.small_integer("interval", c.insertion.interval);
  c.insertion.exchange_interval = insertion.small_integer("exchange_interval", c.insertion.exchange_interval);
  c.insertion.teleports = insertion.real("teleports", c.insertion.teleports);
  c.insertion.pilot_steps = insertion.integer("pilot_steps", c.insertion.pilot_steps);
  given.has_staged_keys = table && table->size() > (insertion.find("method") ? 1u : 0u);
  insertion.reject_unknown_keys();
}

void read_output(const toml::table* table, RunConfig& c) {
  Section output(table, "output");
  c.output.file = output.string("file", c.output.file);
  c.output.sample_interval = output.small_integer("sample_interval", c.output.sample_interval);
  c.output.snapshot_interval = output.small_integer("snapshot_interval", c.output.snapshot_interval);
  c.output.checkpoint_interval = output.small_integer("checkpoint_interval", c.output.checkpoint_interval);
  c.output.spectrum_q_max = output.real("spectrum_q_max", c.output.spectrum_q_max);
  c.output.test_area_epsilon = output.real("test_area_epsilon", c.output.test_area_epsilon);
  c.output.curvature_bins = output.small_integer("curvature_bins", c.output.curvature_bins);
  c.output.curvature_min = output.real("curvature_min", c.output.curvature_min);
  c.output.curvature_max = output.real("curvature_max", c.output.curvature_max);
  output.reject_unknown_keys();
}

void check_membrane(const RunConfig& c, const GivenKeys& given) {
  check_range("membrane.nx", c.membrane.nx, 3, 4096, "[3, 4096]");
  check_range("membrane.ny", c.membrane.ny, 4, 4096, "[4, 4096]");
  if (c.membrane.ny % 2 != 0) fail("membrane.ny", std::to_string(c.membrane.ny), "must be even");
  if (int(given.has_link) + int(!c.membrane.excess_area.empty()) + int(c.membrane.by_frame_tension()) > 1)
    throw ConfigError("membrane: give one of link_length, excess_area and frame_tension");
  // |tau| of 100 kT/a0^2 stretches every tether to its bound long before; the limit keeps
  // tau dA_p finite and says the value was meant.
  check_each("membrane.frame_tension", c.membrane.frame_tension, -100.0, 100.0, "[-100, 100] kT/a0^2");
  if (given.has_box_keys && !c.membrane.by_frame_tension())
    throw ConfigError("run.box_moves, run.box_step and run.tune_box_step need membrane.frame_tension");
  check_range("run.box_step", c.run.box_step, static_cast<double>(kMinBoxLogAreaStep),
              static_cast<double>(kMaxBoxLogAreaStep),
              "[1e-6, " + text_of(kMaxBoxLogAreaStep) + "] (largest |d ln A_p| of a box move)");
  check_each("membrane.link_length", c.membrane.link_length, 1.0 + 1e-9, kSqrt3 - 1e-9, "(1, sqrt(3)) a0");
  for (std::size_t i = 0; i < c.membrane.excess_area.size(); ++i)
    link_length_for_excess_area(c.membrane.excess_area[i]);  // throws outside the calibration
  check_each("membrane.kappa", c.membrane.kappa, 1e-6, 1e6, "(0, 1e6] kT");
  check_each("membrane.sigma_bare", c.membrane.sigma_bare, -1e3, 1e3, "[-1000, 1000] kT/a0^2");
  check_range("membrane.initial_noise", c.membrane.initial_noise, 0.0, 0.2, "[0, 0.2] a0");
  // The starting heights differ by up to 2 noise between neighbours: bonds of l^2 + (2 noise)^2.
  {
    const bool by_area = !c.membrane.excess_area.empty();
    const auto& given = by_area ? c.membrane.excess_area : c.membrane.link_length;
    for (std::size_t i = 0; i < given.size(); ++i) {
      const Real l = by_area ? link_length_for_excess_area(given[i]) : given[i];
      const Real reach = l * l + 4 * c.membrane.initial_noise * c.membrane.initial_noise;
      if (reach >= 3)
        fail(std::string(by_area ? "membrane.excess_area" : "membrane.link_length") +
                 (given.size() > 1 ? "[" + std::to_string(i) + "]" : ""),
             text_of(given[i]),
             "with membrane.initial_noise = " + text_of(c.membrane.initial_noise) +
                 " the starting bonds reach l^2 + (2 noise)^2 = " + text_of(reach) +
                 " >= 3 (the tether limit); lower the link length or the noise");
    }
  }
}

void check_proteins(const RunConfig& c) {
  check_each("proteins.c0", c.proteins.c0, -10.0, 10.0, "[-10, 10] 1/a0");
  check_each("proteins.epsilon2", c.proteins.epsilon2, 1e-3, 1e3, "(0, 1000] a0^2");
  const int vertices = c.membrane.nx * c.membrane.ny;
  for (std::size_t i = 0; i < c.proteins.count.size(); ++i) {
    if (c.proteins.count[i] > vertices) {
      fail("proteins.count" + (c.proteins.count.size() > 1 ? "[" + std::to_string(i) + "]" : std::string()),
           std::to_string(c.proteins.count[i]),
           "more fields than vertices (nx * ny = " + std::to_string(vertices) + ")");
    }
  }
  if (c.proteins.cutoff != 0)
    check_range("proteins.cutoff", c.proteins.cutoff, 1.0, 1e3, "0 (exact) or [1, 1000] a0");
}

void check_run(RunConfig& c, const GivenKeys& given) {
  check_range<std::int64_t>("run.steps", c.run.steps, 1, kMaxRunSteps, "[1, 2^50]");
  check_range("run.equilibration_fraction", c.run.equilibration_fraction, 0.0, 0.99, "[0, 0.99]");
  if (given.seed < 0) fail("run.seed", std::to_string(given.seed), "allowed range [0, 2^63)");
  c.run.seed = static_cast<std::uint64_t>(given.seed);
  check_range("run.replicas", c.run.replicas, 1, 1 << 20, "[1, 2^20]");
  check_range("run.vertex_step", c.run.vertex_step, 1e-4, 0.5, "[1e-4, 0.5] a0");
  check_range("run.undulation_amplitude", c.run.undulation_amplitude, 0.01, 10.0, "[0.01, 10]");
  check_range("run.bump_radius", c.run.bump_radius, 1.5, 20.0, "[1.5, 20] a0");
  check_range("run.bump_amplitude", c.run.bump_amplitude, 0.01, 2.0, "[0.01, 2] a0");
  check_range("run.energy_check_interval", c.run.energy_check_interval, 0, 1 << 30, "[0, 2^30] (0: off)");
  if (c.run.max_cells_per_axis != kAutoCells &&
      (c.run.max_cells_per_axis < 0 || c.run.max_cells_per_axis % 2 != 0))
    fail("run.max_cells_per_axis", std::to_string(c.run.max_cells_per_axis), "\"auto\", 0 or an even number");
}

void check_widom(const RunConfig& c) {
  const int vertices = c.membrane.nx * c.membrane.ny;
  check_range("widom.interval", c.widom.interval, 1, 1 << 30, "[1, 2^30] steps");
  check_range("widom.insertions", c.widom.insertions, 0, vertices,
              "[0, nx * ny = " + std::to_string(vertices) + "] (0: no Widom)");
  check_range("widom.curvature_cut", c.widom.curvature_cut, -10.0, 10.0, "[-10, 10] 1/a0");
  check_range("widom.histogram_bins", c.widom.histogram_bins, 1, 100000, "[1, 100000]");
  // Curvatures of a membrane of beads a0 apart lie far inside [-100, 100] 1/a0; the bounds keep
  // every bin edge and width finite.
  check_range("widom.histogram_min", c.widom.histogram_min, -100.0, 100.0, "[-100, 100] 1/a0");
  check_range("widom.histogram_max", c.widom.histogram_max, -100.0, 100.0, "[-100, 100] 1/a0");
  if (!(c.widom.histogram_max > c.widom.histogram_min))
    fail("widom.histogram_max", std::to_string(c.widom.histogram_max), "must exceed widom.histogram_min");
  check_range("widom.block_samples", c.widom.block_samples, 1, 1 << 30, "[1, 2^30] samples");
}

void check_output(const RunConfig& c) {
  if (c.output.file.empty()) fail("output.file", "\"\"", "a file name");
  check_range("output.sample_interval", c.output.sample_interval, 1, 1 << 30, "[1, 2^30] steps");
  check_range("output.snapshot_interval", c.output.snapshot_interval, 0, 1 << 30,
              "[0, 2^30] steps (0: none)");
  check_range("output.checkpoint_interval", c.output.checkpoint_interval, 0, 1 << 30,
              "[0, 2^30] steps (0: only at the end and on signals)");
  check_range("output.spectrum_q_max", c.output.spectrum_q_max, 0.0, 10.0, "[0, 10] 1/a0 (0: no spectrum)");
  check_range("output.test_area_epsilon", c.output.test_area_epsilon, 0.0,
              static_cast<double>(kMaxTestAreaEpsilon), "[0, 0.005] (0: no test-area tension)");
  check_range("output.curvature_bins", c.output.curvature_bins, 1, 100000, "[1, 100000]");
  check_range("output.curvature_min", c.output.curvature_min, -100.0, 100.0, "[-100, 100] 1/a0");
  check_range("output.curvature_max", c.output.curvature_max, -100.0, 100.0, "[-100, 100] 1/a0");
  if (!(c.output.curvature_max > c.output.curvature_min))
    fail("output.curvature_max", std::to_string(c.output.curvature_max), "must exceed output.curvature_min");
}

}  // namespace

RunConfig parse_run_config(const std::string& toml_text, const std::string& source_name) {
  toml::table root;
  try {
    root = toml::parse(toml_text, source_name);
  } catch (const toml::parse_error& error) {
    std::ostringstream message;
    message << source_name << ":" << error.source().begin.line << ":" << error.source().begin.column
            << ": TOML syntax error: " << error.description();
    throw ConfigError(message.str());
  }
  static const std::set<std::string> sections{"membrane", "proteins", "run", "widom", "insertion", "output"};
  for (auto&& [k, node] : root) {
    const std::string name(k.str());
    if (!sections.count(name))
      throw ConfigError("unknown section [" + name +
                        "] (sections: membrane, proteins, run, widom, insertion, output)");
    if (!node.is_table()) throw ConfigError(name + " must be a [section]");
  }
  auto table = [&](const char* name) { return root.get_as<toml::table>(name); };

  RunConfig c;
  c.source_text = toml_text;
  c.source_name = source_name;
  GivenKeys given;
  read_membrane(table("membrane"), c, given);
  read_proteins(table("proteins"), c);
  read_run(table("run"), c, given);
  read_widom(table("widom"), c);
  read_insertion(table("insertion"), c, given);
  read_output(table("output"), c);
  check_membrane(c, given);
  check_proteins(c);
  check_run(c, given);
  check_widom(c);
  validate_insertion(c, given.has_windows, given.has_lambdas, given.has_staged_keys);
  check_output(c);
  return c;
}

RunConfig load_run_config(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError("cannot read config file " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_run_config(text.str(), path);
}

std::vector<SweepPoint> sweep_points(const RunConfig& config) {
  const bool by_area = !config.membrane.excess_area.empty(), by_tension = config.membrane.by_frame_tension();
  const std::vector<Real>& lengths = by_tension ? config.membrane.frame_tension
                                     : by_area  ? config.membrane.excess_area
                                                : config.membrane.link_length;
  std::vector<SweepPoint> points;
  for (Real kappa : config.membrane.kappa)
    for (Real sigma : config.membrane.sigma_bare)
      for (Real length : lengths)
        for (Real c0 : config.proteins.c0)
          for (Real epsilon2 : config.proteins.epsilon2)
            for (int count : config.proteins.count) {
              SweepPoint p;
              p.parameters.kappa = kappa;
              p.parameters.sigma_bare = sigma;
              p.parameters.c0 = c0;
              p.parameters.epsilon2 = epsilon2;
              p.parameters.field_cutoff = config.proteins.cutoff_for(epsilon2);
              p.parameters.link_length = by_tension ? kDefaultLinkLength
                                         : by_area  ? link_length_for_excess_area(length)
                                                    : length;
              p.parameters.frame_tension = by_tension ? length : 0.0;
              p.excess_area_target = by_area ? length : 0.0;
              p.protein_count = count;
              points.push_back(p);
            }
  return points;
}

Real link_length_for_excess_area(Real excess_area) {
  const auto& table = excess_area_calibration();
  // Excess area falls with l: the table is sorted by l ascending, A/A_p descending.
  const Real largest = table.front().excess_area, smallest = table.back().excess_area;
  if (!(excess_area <= largest && excess_area >= smallest)) {
    std::ostringstream range;
    range << "allowed range [" << smallest << ", " << largest
          << "] (the calibration of docs/validation.md; give link_length for other values)";
    std::ostringstream v;
    v << excess_area;
    fail("membrane.excess_area", v.str(), range.str());
  }
  for (std::size_t i = 1; i < table.size(); ++i) {
    if (excess_area >= table[i].excess_area) {
      const auto& a = table[i - 1];
      const auto& b = table[i];
      const Real t = (excess_area - a.excess_area) / (b.excess_area - a.excess_area);
      return a.link_length + t * (b.link_length - a.link_length);
    }
  }
  return table.back().link_length;
}

std::int64_t equilibration_steps(const RunConfig& config) {
  return static_cast<std::int64_t>(std::llround(config.run.equilibration_fraction * config.run.steps));
}

std::int64_t batch_replica_count(const RunConfig& c) {
  const std::size_t lengths = c.membrane.by_frame_tension()    ? c.membrane.frame_tension.size()
                              : c.membrane.excess_area.empty() ? c.membrane.link_length.size()
                                                               : c.membrane.excess_area.size();
  double points = double(c.membrane.kappa.size()) * c.membrane.sigma_bare.size() * lengths *
                  c.proteins.c0.size() * c.proteins.epsilon2.size() * c.proteins.count.size();
  const double total = points * c.run.replicas * (c.insertion.staged() ? c.insertion.windows : 1);
  return total > 9e18 ? std::numeric_limits<std::int64_t>::max() : static_cast<std::int64_t>(total);
}

double estimated_host_memory(const RunConfig& c, int ranks, int ranks_on_node) {
  const double R = static_cast<double>(batch_replica_count(c));
  const double N = double(c.membrane.nx) * c.membrane.ny;
  const double samples = double(c.run.steps) / c.output.sample_interval;
  const double staged_samples =
      c.insertion.staged() ? double(c.run.steps - equilibration_steps(c)) / c.insertion.interval : 0.0;
  // Per replica: the record (time series, staged samples, histograms) and the sampler with it.
  const double record = samples * 12 * 8 + staged_samples * 6 * 8 + c.output.curvature_bins * 8 +
                        (3.0 + c.widom.histogram_bins) * 40;
  const double replica = 1500.0 * N + record;
  const double process = 64 << 20;
  if (ranks <= 1) return R * replica + process;
  // Ranks run blocks of whole units (a replica, or a window ladder): the largest share, on every
  // rank of this node. Rank 0 also holds every replica's record and chain state at each
  // checkpoint, three times over (the ranks' file images, their decoded parts, the merged copy):
  // positions, rings, degrees and field hosts, 24 + 4 kMaxDegree + 8 bytes per vertex.
  const double unit = c.insertion.staged() ? c.insertion.windows : 1;
  const double share = std::ceil(R / unit / ranks) * unit;
  return ranks_on_node * (share * replica + process) + 3 * R * (record + 80.0 * N);
}

double physical_memory_bytes() {
  return static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
}

void check_host_memory(const RunConfig& c, double available_bytes, int ranks, int ranks_on_node) {
  const double need = estimated_host_memory(c, ranks, ranks_on_node);
  if (need <= 0.8 * available_bytes) return;
  std::ostringstream m;
  m << std::setprecision(3) << "the run needs about " << need / (1 << 30) << " GiB of host memory";
  if (ranks > 1) m << " on a node of " << ranks_on_node << " of its " << ranks << " MPI ranks";
  m << " (" << batch_replica_count(c) << " replicas x " << c.membrane.nx * c.membrane.ny << " vertices, "
    << c.run.steps / c.output.sample_interval << " samples), more than 80 % of the "
    << available_bytes / (1 << 30) << " GiB this machine has; " << (ranks > 1 ? "use more nodes, " : "")
    << "split the sweep or sample less often";
  throw ConfigError(m.str());
}

namespace {

// section.key -> the value as TOML text.
std::map<std::string, std::string> flat_keys(const std::string& text) {
  const toml::table root = toml::parse(text);
  std::map<std::string, std::string> out;
  for (auto&& [section, node] : root) {
    if (const toml::table* table = node.as_table()) {
      for (auto&& [key, value] : *table) {
        std::ostringstream v;
        if (const toml::array* array = value.as_array())
          v << *array;
        else if (const toml::table* inner = value.as_table())
          v << *inner;
        else
          value.visit([&](auto&& x) { v << x; });
        out[std::string(section.str()) + "." + std::string(key.str())] = v.str();
      }
    } else {
      out[std::string(section.str())] = "?";
    }
  }
  return out;
}

}  // namespace

std::vector<std::string> differing_config_keys(const std::string& a, const std::string& b) {
  std::map<std::string, std::string> x, y;
  try {
    x = flat_keys(a);
    y = flat_keys(b);
  } catch (const toml::parse_error&) {
    return {"<syntax>"};
  }
  std::vector<std::string> out;
  for (const auto& [key, value] : x)
    if (!y.count(key) || y.at(key) != value) out.push_back(key);
  for (const auto& [key, value] : y)
    if (!x.count(key)) out.push_back(key);
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace memtube
