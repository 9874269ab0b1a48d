#include "results_layout.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

namespace memtube {

// The text of python/memtube/results_layout.toml (generated source, CMakeLists.txt).
extern const char* const kResultsLayoutText;

namespace {

enum class StoredType { float64, int32, int64, uint32 };

// An axis length or a bound: a number, or a symbol plus an offset.
struct Extent {
  std::string symbol;  // empty: `offset` alone
  std::int64_t offset = 0;
  std::string text;
};

struct Bound {
  bool present = false, symbolic = false;
  double value = 0;
  Extent extent;
};

struct DatasetRule {
  std::string path;
  StoredType type = StoredType::float64;
  std::vector<Extent> shape;
  bool empty_ok = false, nan_ok = false, plus_inf_ok = false, minus_inf_ok = false;
  Bound min, max, above, below;
};

Extent parse_extent(const toml::node& node, const std::string& path) {
  Extent e;
  if (const auto* n = node.as_integer()) {
    e.offset = n->get();
    e.text = std::to_string(e.offset);
    return e;
  }
  const auto* s = node.as_string();
  if (!s) throw std::logic_error("results layout: " + path + ": an extent is a number or a symbol");
  e.text = s->get();
  const auto sign = e.text.find_first_of("+-");
  e.symbol = e.text.substr(0, sign);
  if (sign != std::string::npos) e.offset = std::stoll(e.text.substr(sign));
  return e;
}

Bound parse_bound(const toml::table& table, const char* key, const std::string& path) {
  Bound b;
  const toml::node* node = table.get(key);
  if (!node) return b;
  b.present = true;
  if (node->is_string()) {
    b.symbolic = true;
    b.extent = parse_extent(*node, path);
  } else if (const auto v = node->value<double>()) {
    b.value = *v;
  } else {
    throw std::logic_error("results layout: " + path + ": " + key + " is not a number");
  }
  return b;
}

std::vector<DatasetRule> parse_layout(const char* table) {
  const toml::table layout = toml::parse(kResultsLayoutText);
  std::vector<DatasetRule> rules;
  const toml::array* entries = layout[table].as_array();
  if (!entries) throw std::logic_error(std::string("results layout: no [[") + table + "]] entries");
  for (const toml::node& entry : *entries) {
    const toml::table& t = *entry.as_table();
    DatasetRule r;
    r.path = t["path"].value_or(std::string());
    const std::string type = t["type"].value_or(std::string());
    if (type == "float64")
      r.type = StoredType::float64;
    else if (type == "int32")
      r.type = StoredType::int32;
    else if (type == "int64")
      r.type = StoredType::int64;
    else if (type == "uint32")
      r.type = StoredType::uint32;
    else
      throw std::logic_error("results layout: " + r.path + ": unknown type " + type);
    for (const toml::node& axis : *t["shape"].as_array()) r.shape.push_back(parse_extent(axis, r.path));
    r.empty_ok = t["empty_ok"].value_or(false);
    r.nan_ok = t["nan"].value_or(false);
    const std::string inf = t["inf"].value_or(std::string());
    r.plus_inf_ok = inf == "+" || inf == "both";
    r.minus_inf_ok = inf == "-" || inf == "both";
    r.min = parse_bound(t, "min", r.path);
    r.max = parse_bound(t, "max", r.path);
    r.above = parse_bound(t, "above", r.path);
    r.below = parse_bound(t, "below", r.path);
    rules.push_back(std::move(r));
  }
  return rules;
}

const std::vector<DatasetRule>& layout_rules(LayoutTable table) {
  static const std::vector<DatasetRule> results = parse_layout("dataset"),
                                        snapshots = parse_layout("snapshot");
  return table == LayoutTable::results ? results : snapshots;
}

const char* type_name(StoredType t) {
  switch (t) {
    case StoredType::float64:
      return "float64";
    case StoredType::int32:
      return "int32";
    case StoredType::int64:
      return "int64";
    case StoredType::uint32:
      return "uint32";
  }
  return "?";
}

// The dataset's stored type, as the layout names it ("" for any other).
std::string stored_type(hid_t dataset) {
  const hid_t type = H5Dget_type(dataset);
  if (type < 0) return "";
  const H5T_class_t type_class = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  const H5T_sign_t sign = type_class == H5T_INTEGER ? H5Tget_sign(type) : H5T_SGN_ERROR;
  const H5T_order_t order = H5Tget_order(type);
  H5Tclose(type);
  // Native little-endian numbers only: anything else would be converted on reading.
  if (order != H5T_ORDER_LE) return "";
  if (type_class == H5T_FLOAT && size == 8) return "float64";
  if (type_class == H5T_INTEGER && size == 4 && sign == H5T_SGN_2) return "int32";
  if (type_class == H5T_INTEGER && size == 8 && sign == H5T_SGN_2) return "int64";
  if (type_class == H5T_INTEGER && size == 4 && sign == H5T_SGN_NONE) return "uint32";
  return "";
}

std::string describe_shape(const std::vector<hsize_t>& dims) {
  std::string text = "(";
  for (std::size_t i = 0; i < dims.size(); ++i) text += (i ? ", " : "") + std::to_string(dims[i]);
  return text + (dims.size() == 1 ? ",)" : ")");
}

std::string declared_shape(const DatasetRule& r) {
  std::string text = "(";
  for (std::size_t i = 0; i < r.shape.size(); ++i) text += (i ? ", " : "") + r.shape[i].text;
  return text + (r.shape.size() == 1 ? ",)" : ")");
}

// The shortest %g text that reads back as v (the Python reader words it the same way).
std::string number_text(double v) {
  char text[32];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, v);
    if (std::strtod(text, nullptr) == v) break;
  }
  return text;
}

class LayoutCheck {
 public:
  LayoutCheck(std::string label, LayoutSymbols& symbols) : label_(std::move(label)), symbols_(symbols) {}

  void check(const hdf5::Location& root, const DatasetRule& rule) const {
    if (H5Lexists(root.id(), rule.path.c_str(), H5P_DEFAULT) <= 0) return;
    const std::string name = label_ + rule.path;
    const hid_t dataset = H5Dopen2(root.id(), rule.path.c_str(), H5P_DEFAULT);
    if (dataset < 0) throw std::runtime_error(name + ": not a dataset");
    struct Closer {
      hid_t id;
      ~Closer() { H5Dclose(id); }
    } closer{dataset};
    if (stored_type(dataset) != type_name(rule.type))
      throw std::runtime_error(name + ": not stored as " + type_name(rule.type));
    const std::vector<hsize_t> dims = root.dims(rule.path);
    const bool empty = dims.size() == 1 && dims[0] == 0;
    if (!(empty && rule.empty_ok)) check_shape(name, rule, dims);
    hsize_t total = 1;
    for (hsize_t d : dims) total *= d;
    if (total == 0) return;
    if (rule.type == StoredType::float64) {
      std::vector<double> values(total);
      if (H5Dread(dataset, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
        throw std::runtime_error(name + ": cannot read");
      for (hsize_t i = 0; i < total; ++i) check_real(name, rule, i, values[i]);
    } else {
      std::vector<std::int64_t> values(total);
      if (H5Dread(dataset, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
        throw std::runtime_error(name + ": cannot read");
      for (hsize_t i = 0; i < total; ++i) check_integer(name, rule, i, values[i]);
    }
  }

 private:
  void check_shape(const std::string& name, const DatasetRule& rule, const std::vector<hsize_t>& dims) const {
    if (dims.size() != rule.shape.size())
      throw std::runtime_error(name + ": shape " + describe_shape(dims) + ", expected " +
                               declared_shape(rule));
    for (std::size_t a = 0; a < dims.size(); ++a) {
      const Extent& e = rule.shape[a];
      const auto length = static_cast<std::int64_t>(dims[a]);
      if (e.symbol.empty()) {
        if (length != e.offset)
          throw std::runtime_error(name + ": shape " + describe_shape(dims) + ", expected " +
                                   declared_shape(rule));
        continue;
      }
      const auto bound = symbols_.find(e.symbol);
      if (bound == symbols_.end()) {
        if (length - e.offset < 0)
          throw std::runtime_error(name + ": shape " + describe_shape(dims) + ", expected " +
                                   declared_shape(rule));
        symbols_[e.symbol] = length - e.offset;
      } else if (bound->second + e.offset != length) {
        throw std::runtime_error(name + ": shape " + describe_shape(dims) + ", expected " +
                                 declared_shape(rule) + " with " + e.symbol + " = " +
                                 std::to_string(bound->second));
      }
    }
  }

  double bound_value(const Bound& b) const {
    if (!b.symbolic) return b.value;
    const auto bound = symbols_.find(b.extent.symbol);
    // A bound on a symbol no dataset has bound yet constrains nothing here; the code's own
    // checks (e.g. against the replica table) hold then.
    if (bound == symbols_.end()) return std::numeric_limits<double>::quiet_NaN();
    return static_cast<double>(bound->second + b.extent.offset);
  }

  std::string bounds_text(const DatasetRule& r) const {
    std::string text;
    auto add = [&](const Bound& b, const char* word) {
      if (!b.present) return;
      text += (text.empty() ? "" : " and ") + std::string(word) + " " +
              (b.symbolic ? b.extent.text : number_text(b.value));
    };
    add(r.min, ">=");
    add(r.above, ">");
    add(r.max, "<=");
    add(r.below, "<");
    return text;
  }

  template <class T>
  bool within(const DatasetRule& r, T v) const {
    const auto ok = [&](const Bound& b, auto compare) {
      if (!b.present) return true;
      const double limit = bound_value(b);
      return std::isnan(limit) || compare(static_cast<double>(v), limit);
    };
    // Integers are compared exactly where they fit a double's mantissa; beyond 2^53 the compare is
    // still right for these bounds (all far below).
    return ok(r.min, [](double x, double l) { return x >= l; }) &&
           ok(r.max, [](double x, double l) { return x <= l; }) &&
           ok(r.above, [](double x, double l) { return x > l; }) &&
           ok(r.below, [](double x, double l) { return x < l; });
  }

  void check_real(const std::string& name, const DatasetRule& r, hsize_t i, double v) const {
    const std::string where = name + ": index " + std::to_string(i) + ": ";
    if (std::isnan(v)) {
      if (!r.nan_ok) throw std::runtime_error(where + "NaN, expected a number");
      return;
    }
    if (std::isinf(v)) {
      if (!(v > 0 ? r.plus_inf_ok : r.minus_inf_ok))
        throw std::runtime_error(where + (v > 0 ? "+inf" : "-inf") + ", expected a finite number");
      return;
    }
    if (!within(r, v)) throw std::runtime_error(where + number_text(v) + ", expected " + bounds_text(r));
  }

  void check_integer(const std::string& name, const DatasetRule& r, hsize_t i, std::int64_t v) const {
    // The int64 image of an int32 or uint32 dataset holds its value exactly.
    if (!within(r, v))
      throw std::runtime_error(name + ": index " + std::to_string(i) + ": " + std::to_string(v) +
                               ", expected " + bounds_text(r));
  }

  const std::string label_;
  LayoutSymbols& symbols_;
};

}  // namespace

void check_results_layout(const hdf5::Location& root, LayoutSymbols& symbols, const std::string& where,
                          LayoutTable table) {
  const LayoutCheck check("damaged results file: " + where, symbols);
  for (const DatasetRule& rule : layout_rules(table)) check.check(root, rule);
}

}  // namespace memtube
