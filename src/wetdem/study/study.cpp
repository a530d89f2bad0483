#include "wetdem/study/study.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "wetdem/core/error.hpp"
#include "wetdem/run/run.hpp"
#include "wetdem/scene/setup.hpp"

namespace fs = std::filesystem;

namespace wetdem {

namespace {

int line_of(const toml::node& n) {
  return static_cast<int>(n.source().begin.line);
}

struct Where {
  std::string file;
  [[noreturn]] void fail(const toml::node& n, const std::string& what) const {
    throw InputError(fmt::format("{}:{}: {}", file, line_of(n), what));
  }
  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(fmt::format("{}:{}: {}", file, line, what));
  }
};

// A TOML scalar as a --set value (TOML syntax) and as the text of a coordinate.
std::string toml_value_text(const toml::node& n) {
  if (const auto* s = n.as_string()) {
    std::string out = "\"";
    for (char ch : s->get()) {
      if (ch == '"' || ch == '\\') out += '\\';
      out += ch;
    }
    return out + "\"";
  }
  if (const auto* d = n.as_floating_point()) return fmt::format("{}", d->get());
  if (const auto* i = n.as_integer()) return fmt::format("{}", i->get());
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  return "";
}

std::string coordinate_text(const toml::node& n) {
  if (const auto* s = n.as_string()) return s->get();
  return toml_value_text(n);
}

bool is_scalar(const toml::node& n) {
  return n.is_string() || n.is_floating_point() || n.is_integer() || n.is_boolean();
}

void check_keys(const Where& w, const toml::table& t, const std::string& section,
                const std::set<std::string>& allowed) {
  for (const auto& [k, v] : t)
    if (!allowed.count(std::string(k.str()))) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      w.fail(v, fmt::format("unknown key '{}' in {} (allowed: {})", k.str(), section, list));
    }
}

std::string get_string(const Where& w, const toml::table& t, const std::string& key,
                       const std::string& fallback) {
  const toml::node* n = t.get(key);
  if (!n) return fallback;
  if (!n->is_string()) w.fail(*n, fmt::format("'{}' must be a string", key));
  return n->as_string()->get();
}

std::vector<std::string> get_sets(const Where& w, const toml::table& t) {
  std::vector<std::string> out;
  const toml::node* n = t.get("set");
  if (!n) return out;
  const auto* a = n->as_array();
  if (!a) w.fail(*n, "'set' must be a list of \"key=value\" strings, e.g. [\"drum.rpm=45\"]");
  for (const auto& e : *a) {
    if (!e.is_string() || e.as_string()->get().find('=') == std::string::npos)
      w.fail(e, "'set' must be a list of \"key=value\" strings, e.g. [\"drum.rpm=45\"]");
    out.push_back(e.as_string()->get());
  }
  return out;
}

void check_name(const Where& w, const toml::node& n, const std::string& name,
                const std::string& what) {
  if (name.empty() || name.size() > 120 || name == "." || name == "..")
    w.fail(n, fmt::format("{} '{}' must be 1-120 characters", what, name));
  for (char ch : name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '.' || ch == '_' || ch == '-' ||
          ch == '+'))
      w.fail(n, fmt::format("{} '{}' may hold only letters, digits and . _ - + (it names a "
                            "directory), not '{}'",
                            what, name, ch));
}

struct Axis {
  std::string name;
  std::vector<std::string> keys;
  std::vector<const toml::node*> values;
  std::vector<std::string> labels;
  bool in_name = true;
  int line = 0;
};

std::string absolute_case(const std::string& study_path, const std::string& case_file) {
  if (case_file.empty()) return "";
  fs::path p(case_file);
  if (p.is_relative()) p = fs::path(study_path).parent_path() / p;
  return fs::weakly_canonical(fs::absolute(p)).string();
}

void resolve_point(const Where& w, StudyPoint& p, const std::vector<std::string>& common) {
  try {
    if (!p.case_file.empty() && !fs::exists(p.case_file))
      throw InputError(fmt::format("the case file '{}' does not exist", p.case_file));
    // the study's common overrides first, then the point's own: the sets a run of the point gets
    std::vector<std::string> all = common;
    all.insert(all.end(), p.sets.begin(), p.sets.end());
    p.sets = std::move(all);
    p.config = p.case_file.empty() ? Config() : Config::from_file(p.case_file);
    for (const auto& s : p.sets) p.config.set(s);
  } catch (const InputError& e) {
    w.fail(p.line, fmt::format("point '{}': {}", p.name, e.what()));
  }
}

const std::set<std::string> figure_fields = {"name",   "title",  "x",      "y",     "yerr",
                                             "lines",  "dashes", "xlog",   "ylog",  "xlabel",
                                             "ylabel", "points", "xscale", "yscale"};
const std::set<std::string> map_fields = {
    "flow_speed",     "granular_temperature", "liquid_per_particle",
    "liquid",         "strain_rate",          "strain_rate_cg",
    "solid_fraction", "rupture_rate",         "liquid_release_rate"};

// [study] replicates = N > 1: every point runs with simulation.seed = 1 .. N. Replicate 1 keeps
// the point's name and case (a study without replicates is its replicate 1), replicate k >= 2 is
// `<point>_seed<k>` with simulation.seed = k set last; seed by seed, "seed" the last coordinate.
// The seeds are the study's: a point whose case sets another seed is refused.
void expand_replicates(const Where& w, Study& st, std::set<std::string>& run_names) {
  if (std::find(st.axes.begin(), st.axes.end(), "seed") != st.axes.end())
    w.fail(st.points.front().line,
           fmt::format("the coordinate 'seed' is the replicates' ([study] replicates = {}); "
                       "rename the axis or point coordinate 'seed'",
                       st.replicates));
  for (const auto& p : st.points) {
    const std::int64_t seed = p.config.get_int("simulation.seed");
    if (seed != 1)
      w.fail(p.line,
             fmt::format("point '{}': simulation.seed = {}, but [study] replicates = {} runs "
                         "every point with simulation.seed = 1 .. {} itself; leave the seed out",
                         p.name, seed, st.replicates, st.replicates));
  }
  st.axes.push_back("seed");
  std::vector<StudyPoint> all;
  all.reserve(st.points.size() * static_cast<std::size_t>(st.replicates));
  for (int k = 1; k <= st.replicates; ++k)
    for (const auto& p : st.points) {
      StudyPoint r = p;
      r.replicate = k;
      r.values.push_back({"seed", std::to_string(k)});
      if (k > 1) {
        r.name = fmt::format("{}_seed{}", p.base, k);
        const std::string set = fmt::format("simulation.seed={}", k);
        r.sets.push_back(set);
        r.config.set(set);
        if (r.name.size() > 120)
          w.fail(p.line, fmt::format("point name '{}' of replicate {} must be 1-120 characters",
                                     r.name, k));
        if (!run_names.insert(r.name).second)
          w.fail(p.line, fmt::format("replicate {} of point '{}' is named '{}', the name of "
                                     "another point",
                                     k, p.base, r.name));
      }
      all.push_back(std::move(r));
    }
  st.points = std::move(all);
}

}  // namespace

Study load_study(const std::string& path) {
  Study st;
  st.path = path;
  const Where w{path};
  {
    std::ifstream in(path);
    if (!in) throw InputError(fmt::format("cannot read the study file '{}'", path));
    std::stringstream ss;
    ss << in.rdbuf();
    st.text = ss.str();
  }
  toml::table root;
  try {
    root = toml::parse(std::string_view(st.text), std::string_view(path));
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: not a valid TOML study file: {}", path,
                                 e.source().begin.line, e.source().begin.column, e.description()));
  }
  check_keys(w, root, "the study file", {"study", "axis", "point", "figure", "maps"});
  const toml::table* head = root["study"].as_table();
  if (!head)
    throw InputError(fmt::format(
        "{}: a study file needs a [study] table (name, case, set; see cases/studies/README.md)",
        path));
  check_keys(w, *head, "[study]",
             {"name", "title", "thesis", "case", "set", "combine", "threads", "replicates"});
  st.name = get_string(w, *head, "name", fs::path(path).stem().string());
  check_name(w, head->get("name") ? *head->get("name") : static_cast<const toml::node&>(*head),
             st.name, "[study] name");
  st.title = get_string(w, *head, "title", st.name);
  st.thesis = get_string(w, *head, "thesis", "");
  const std::string base_case = absolute_case(path, get_string(w, *head, "case", ""));
  const std::vector<std::string> common = get_sets(w, *head);
  const std::string combine = get_string(w, *head, "combine", "cross");
  if (combine != "cross" && combine != "zip")
    w.fail(*head->get("combine"),
           fmt::format("[study] combine = \"{}\": allowed \"cross\" (every combination of the "
                       "axes) or \"zip\" (the i-th values of all axes together)",
                       combine));
  if (const auto* n = head->get("threads")) {
    const auto* i = n->as_integer();
    if (!i || i->get() < 0 || i->get() > 1024)
      w.fail(*n, "[study] threads must be an integer in [0, 1024] (0: cores / jobs)");
    st.threads = static_cast<int>(i->get());
  }
  if (const auto* n = head->get("replicates")) {
    const auto* i = n->as_integer();
    if (!i || i->get() < 1 || i->get() > 1000)
      w.fail(*n, fmt::format("[study] replicates = {} is not allowed (allowed: an integer in "
                             "[1, 1000], the number of seeds 1 .. N every point runs with)",
                             is_scalar(*n) ? toml_value_text(*n) : std::string("a list")));
    st.replicates = static_cast<int>(i->get());
  }

  // --- axes
  std::vector<Axis> axes;
  if (const toml::node* an = root.get("axis")) {
    const auto* arr = an->as_array();
    if (!arr) w.fail(*an, "'axis' must be an array of tables: [[axis]]");
    for (const auto& e : *arr) {
      const auto* t = e.as_table();
      if (!t) w.fail(e, "'axis' must be an array of tables: [[axis]]");
      check_keys(w, *t, "[[axis]]", {"name", "key", "values", "labels", "in_name"});
      Axis a;
      a.line = line_of(e);
      a.name = get_string(w, *t, "name", "");
      if (a.name.empty()) w.fail(e, "[[axis]] needs a name (the coordinate's column in study.csv)");
      check_name(w, e, a.name, "axis name");
      // key: one case key, or a list of keys that take the same value (friction_static and
      // friction_dynamic together); none: a coordinate only (a named case, say)
      if (const toml::node* kn = t->get("key")) {
        std::vector<const toml::node*> nodes;
        if (const auto* ka = kn->as_array())
          for (const auto& k : *ka) nodes.push_back(&k);
        else
          nodes.push_back(kn);
        for (const toml::node* k : nodes) {
          if (!k->is_string())
            w.fail(*k, fmt::format("axis '{}': key must be a case key or a list of them", a.name));
          const std::string key = k->as_string()->get();
          if (!find_key(key) && !is_wall_key(key) && !is_species_key(key))
            w.fail(*k, fmt::format("axis '{}': unknown case key '{}'; did you mean '{}'?", a.name,
                                   key, nearest_key(key)));
          a.keys.push_back(key);
        }
      }
      const auto* vals = t->get("values") ? t->get("values")->as_array() : nullptr;
      if (!vals || vals->empty())
        w.fail(e, fmt::format("axis '{}' needs a non-empty list 'values'", a.name));
      for (const auto& v : *vals) {
        if (!is_scalar(v))
          w.fail(v, fmt::format("axis '{}': values must be numbers, booleans or strings", a.name));
        a.values.push_back(&v);
      }
      if (const auto* ln = t->get("labels")) {
        const auto* la = ln->as_array();
        if (!la || la->size() != vals->size())
          w.fail(*ln, fmt::format("axis '{}': 'labels' must be a list of {} strings, one per "
                                  "value",
                                  a.name, vals->size()));
        for (const auto& l : *la) {
          if (!l.is_string()) w.fail(l, fmt::format("axis '{}': labels must be strings", a.name));
          a.labels.push_back(l.as_string()->get());
        }
      }
      if (const auto* b = t->get("in_name")) {
        if (!b->is_boolean()) w.fail(*b, "'in_name' must be true or false");
        a.in_name = b->as_boolean()->get();
      }
      for (const auto& other : axes)
        if (other.name == a.name) w.fail(e, fmt::format("axis '{}' is given twice", a.name));
      axes.push_back(std::move(a));
      st.axes.push_back(axes.back().name);
    }
  }
  if (combine == "zip")
    for (const auto& a : axes)
      if (a.values.size() != axes.front().values.size())
        w.fail(a.line,
               fmt::format("combine = \"zip\": axis '{}' has {} values, axis '{}' {}", a.name,
                           a.values.size(), axes.front().name, axes.front().values.size()));

  // --- the points of the axes
  if (!axes.empty()) {
    std::size_t count = combine == "zip" ? axes.front().values.size() : 1;
    if (combine == "cross")
      for (const auto& a : axes) {
        if (count > 100000 / a.values.size())
          w.fail(a.line, "the axes cross into more than 100000 points; split the study");
        count *= a.values.size();
      }
    for (std::size_t k = 0; k < count; ++k) {
      StudyPoint p;
      p.case_file = base_case;
      p.line = axes.front().line;
      std::size_t rest = k;
      std::vector<std::size_t> index(axes.size());
      for (std::size_t ai = axes.size(); ai-- > 0;) {  // the first axis varies slowest
        const std::size_t n = axes[ai].values.size();
        index[ai] = combine == "zip" ? k : rest % n;
        rest /= n;
      }
      for (std::size_t ai = 0; ai < axes.size(); ++ai) {
        const Axis& a = axes[ai];
        const toml::node& v = *a.values[index[ai]];
        const std::string text = a.labels.empty() ? coordinate_text(v) : a.labels[index[ai]];
        p.values.push_back({a.name, text});
        if (a.in_name) p.name += (p.name.empty() ? "" : "_") + a.name + text;
        for (const auto& key : a.keys) p.sets.push_back(key + "=" + toml_value_text(v));
      }
      if (p.name.empty()) p.name = fmt::format("point{}", k);
      check_name(w, *axes.front().values.front(), p.name, "point name");
      st.points.push_back(std::move(p));
    }
  }

  // --- named points
  if (const toml::node* pn = root.get("point")) {
    const auto* arr = pn->as_array();
    if (!arr) w.fail(*pn, "'point' must be an array of tables: [[point]]");
    for (const auto& e : *arr) {
      const auto* t = e.as_table();
      if (!t) w.fail(e, "'point' must be an array of tables: [[point]]");
      check_keys(w, *t, "[[point]]", {"name", "case", "set", "values"});
      StudyPoint p;
      p.line = line_of(e);
      p.name = get_string(w, *t, "name", "");
      if (p.name.empty()) w.fail(e, "[[point]] needs a name (its directory under points/)");
      check_name(w, e, p.name, "point name");
      const std::string own = get_string(w, *t, "case", "");
      p.case_file = own.empty() ? base_case : absolute_case(path, own);
      p.sets = get_sets(w, *t);
      std::map<std::string, std::string> given;
      if (const auto* vn = t->get("values")) {
        const auto* vt = vn->as_table();
        if (!vt) w.fail(*vn, "'values' must be a table of coordinates, e.g. { case = 2 }");
        for (const auto& [k, v] : *vt) {
          if (!is_scalar(v))
            w.fail(v, fmt::format("point '{}': coordinate '{}' must be a number, boolean or "
                                  "string",
                                  p.name, k.str()));
          check_name(w, v, std::string(k.str()), "coordinate name");
          given[std::string(k.str())] = coordinate_text(v);
          if (std::find(st.axes.begin(), st.axes.end(), std::string(k.str())) == st.axes.end())
            st.axes.push_back(std::string(k.str()));
        }
      }
      for (const auto& a : st.axes)
        if (given.count(a)) p.values.push_back({a, given[a]});
      st.points.push_back(std::move(p));
    }
  }
  if (st.points.empty())
    throw InputError(
        fmt::format("{}: the study has no points: give [[axis]] tables with values, "
                    "or [[point]] tables",
                    path));
  // every point carries every coordinate (empty where a named point does not give it)
  for (auto& p : st.points) {
    std::vector<StudyValue> all;
    for (const auto& a : st.axes) {
      std::string text;
      for (const auto& v : p.values)
        if (v.axis == a) text = v.text;
      all.push_back({a, text});
    }
    p.values = std::move(all);
  }
  std::set<std::string> names;
  for (auto& p : st.points) {
    if (!names.insert(p.name).second)
      w.fail(p.line, fmt::format("two points are named '{}'", p.name));
    p.base = p.name;
  }
  for (auto& p : st.points) resolve_point(w, p, common);
  std::set<std::string> run_names = names;  // the run directories ([maps] may name replicates)
  if (st.replicates > 1) expand_replicates(w, st, run_names);

  // --- figures and map panels, checked here, drawn by the study's figures script
  st.figures = nlohmann::json::object();
  st.figures["figures"] = nlohmann::json::array();
  if (const toml::node* fn = root.get("figure")) {
    const auto* arr = fn->as_array();
    if (!arr) w.fail(*fn, "'figure' must be an array of tables: [[figure]]");
    for (const auto& e : *arr) {
      const auto* t = e.as_table();
      if (!t) w.fail(e, "'figure' must be an array of tables: [[figure]]");
      check_keys(w, *t, "[[figure]]", figure_fields);
      nlohmann::json f = nlohmann::json::object();
      for (const auto& [k, v] : *t) {
        const std::string key(k.str());
        if (key == "xlog" || key == "ylog") {
          if (!v.is_boolean()) w.fail(v, fmt::format("[[figure]] {} must be true or false", key));
          f[key] = v.as_boolean()->get();
        } else if (key == "xscale" || key == "yscale") {
          const double factor = v.is_floating_point() ? v.as_floating_point()->get()
                                : v.is_integer()      ? static_cast<double>(v.as_integer()->get())
                                                      : 0.0;
          if (!(factor > 0.0))
            w.fail(v, fmt::format("[[figure]] {} must be a positive number (the factor the "
                                  "values are multiplied by, e.g. 1e3 for N -> mN)",
                                  key));
          f[key] = factor;
        } else if (key == "points") {
          const auto* pa = v.as_array();
          if (!pa) w.fail(v, "[[figure]] points must be a list of point names");
          f[key] = nlohmann::json::array();
          for (const auto& pv : *pa) {
            if (!pv.is_string() || !names.count(pv.as_string()->get()))
              w.fail(pv, fmt::format("[[figure]] points: '{}' is not a point of the study{}",
                                     coordinate_text(pv),
                                     st.replicates > 1 ? " (name a point, not a replicate)" : ""));
            f[key].push_back(pv.as_string()->get());
          }
        } else {
          if (!v.is_string()) w.fail(v, fmt::format("[[figure]] {} must be a string", key));
          f[key] = v.as_string()->get();
        }
      }
      if (!f.contains("name") || !f.contains("x") || !f.contains("y"))
        w.fail(e,
               "[[figure]] needs name, x and y (x: an axis or a summary field; y: a "
               "summary field such as angle_of_repose_mean)");
      for (const char* axis_key : {"lines", "dashes"})
        if (f.contains(axis_key) && std::find(st.axes.begin(), st.axes.end(),
                                              f[axis_key].get<std::string>()) == st.axes.end())
          w.fail(e, fmt::format("[[figure]] {} = \"{}\" is not an axis of the study", axis_key,
                                f[axis_key].get<std::string>()));
      st.figures["figures"].push_back(f);
    }
  }
  if (const toml::node* mn = root.get("maps")) {
    const auto* t = mn->as_table();
    if (!t) w.fail(*mn, "'maps' must be a table: [maps] points = [...], fields = [...]");
    check_keys(w, *t, "[maps]", {"points", "fields"});
    nlohmann::json m = nlohmann::json::object();
    for (const char* key : {"points", "fields"}) {
      const auto* a = t->get(key) ? t->get(key)->as_array() : nullptr;
      if (!a || a->empty()) w.fail(*mn, fmt::format("[maps] needs a non-empty list '{}'", key));
      m[key] = nlohmann::json::array();
      for (const auto& v : *a) {
        const std::string s = v.is_string() ? v.as_string()->get() : coordinate_text(v);
        if (std::string(key) == "points" && !run_names.count(s))
          w.fail(v, fmt::format("[maps] points: '{}' is not a point of the study", s));
        if (std::string(key) == "fields" && !map_fields.count(s)) {
          std::string list;
          for (const auto& f : map_fields) list += (list.empty() ? "" : ", ") + f;
          w.fail(v, fmt::format("[maps] fields: '{}' is not a map of the analysis (allowed: {})", s,
                                list));
        }
        m[key].push_back(s);
      }
    }
    st.figures["maps"] = m;
  }
  return st;
}

void check_study(const Study& study) {
  const Where w{study.path};
  for (const auto& p : study.points) {
    try {
      (void)build_system(p.config);
    } catch (const InputError& e) {
      w.fail(p.line, fmt::format("point '{}': {}", p.name, e.what()));
    }
  }
}

namespace {

// A CSV cell: quoted when it holds a comma, a quote or a line break (RFC 4180).
std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) out += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return out + "\"";
}

void flatten(const nlohmann::json& j, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    const auto& v = it.value();
    if (v.is_object())
      flatten(v, key, out);
    else if (v.is_number() || v.is_boolean())
      out.emplace_back(key, v.dump());
    else if (v.is_null())
      out.emplace_back(key, "");
  }
}

// The numbers of a summary (no booleans, no nulls) as dotted keys, in the summary's order.
void flatten_numbers(const nlohmann::json& j, const std::string& prefix,
                     std::vector<std::pair<std::string, double>>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object())
      flatten_numbers(*it, key, out);
    else if (it->is_number())
      out.emplace_back(key, it->get<double>());
  }
}

}  // namespace

bool run_finished(const std::filesystem::path& dir) {
  std::ifstream in(dir / "run.json");
  if (!in) return false;
  const auto j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() && j.value("finished", false);
}

bool point_finished(const std::filesystem::path& dir) {
  return fs::exists(dir / "summary.json") && run_finished(dir);
}

bool point_failed(const std::filesystem::path& dir) {
  return fs::exists(dir / "failed.txt") && !point_finished(dir);
}

std::string study_table(const Study& study, const std::string& dir) {
  std::vector<std::string> columns;
  std::set<std::string> seen;
  std::vector<std::map<std::string, std::string>> rows;
  std::vector<std::string> status;
  for (const auto& p : study.points) {
    const fs::path pd = fs::path(dir) / "points" / p.name;
    std::map<std::string, std::string> row;
    std::string state = "not started";
    if (point_finished(pd)) {
      std::ifstream in(pd / "summary.json");
      const auto j = nlohmann::json::parse(in, nullptr, false);
      if (j.is_discarded() || !j.is_object()) {
        state = "unreadable summary";
      } else {
        state = "finished";
        std::vector<std::pair<std::string, std::string>> cells;
        flatten(j, "", cells);
        for (const auto& [k, v] : cells) {
          row[k] = v;
          if (seen.insert(k).second) columns.push_back(k);
        }
      }
    } else if (point_failed(pd)) {
      state = "failed";
    } else if (fs::exists(pd / "case.toml")) {
      state = "unfinished";
    }
    rows.push_back(std::move(row));
    status.push_back(state);
  }
  std::string out = "point,status";
  for (const auto& a : study.axes) out += "," + a;
  for (const auto& c : columns) out += "," + c;
  out += "\n";
  for (std::size_t i = 0; i < study.points.size(); ++i) {
    out += fmt::format("{},{}", study.points[i].name, status[i]);
    for (const auto& v : study.points[i].values) out += fmt::format(",{}", csv_cell(v.text));
    for (const auto& c : columns) {
      const auto it = rows[i].find(c);
      out += fmt::format(",{}", it == rows[i].end() ? std::string() : it->second);
    }
    out += "\n";
  }
  return out;
}

std::string study_replicate_table(const Study& study, const std::string& dir) {
  // the points of the study file, in the order of their first replicate
  std::vector<std::string> bases;
  std::map<std::string, std::vector<const StudyPoint*>> replicates;
  for (const auto& p : study.points) {
    if (!replicates.count(p.base)) bases.push_back(p.base);
    replicates[p.base].push_back(&p);
  }
  std::vector<std::string> columns;
  std::set<std::string> seen;
  std::map<std::string, std::map<std::string, std::vector<double>>> values;  // base, column
  std::map<std::string, std::size_t> finished;
  for (const auto& p : study.points) {
    const fs::path pd = fs::path(dir) / "points" / p.name;
    if (!point_finished(pd)) continue;
    std::ifstream in(pd / "summary.json");
    const auto j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object()) continue;
    ++finished[p.base];
    std::vector<std::pair<std::string, double>> cells;
    flatten_numbers(j, "", cells);
    for (const auto& [k, v] : cells) {
      values[p.base][k].push_back(v);
      if (seen.insert(k).second) columns.push_back(k);
    }
  }
  std::vector<std::string> axes;  // the coordinates but the replicates' seed
  for (const auto& a : study.axes)
    if (a != "seed") axes.push_back(a);
  std::string out = "point,replicates,finished";
  for (const auto& a : axes) out += "," + a;
  for (const auto& c : columns) out += fmt::format(",{},{}_se,{}_n", c, c, c);
  out += "\n";
  for (const auto& base : bases) {
    const StudyPoint& first = *replicates[base].front();
    out += fmt::format("{},{},{}", base, replicates[base].size(), finished[base]);
    for (const auto& a : axes)
      for (const auto& v : first.values)
        if (v.axis == a) out += fmt::format(",{}", csv_cell(v.text));
    for (const auto& c : columns) {
      const std::vector<double>& x = values[base][c];
      const std::size_t n = x.size();
      std::string mean, se;
      if (n > 0) {
        // about the first value: equal values give that value and a standard error of 0 exactly
        double sum = 0.0;
        for (double v : x) sum += v - x.front();
        const double m = x.front() + sum / static_cast<double>(n);
        mean = fmt::format("{}", m);
        if (n > 1) {
          double squares = 0.0;
          for (double v : x) squares += (v - m) * (v - m);
          const double sd = std::sqrt(squares / static_cast<double>(n - 1));
          se = fmt::format("{}", sd / std::sqrt(static_cast<double>(n)));
        }
      }
      out += fmt::format(",{},{},{}", mean, se, n);
    }
    out += "\n";
  }
  return out;
}

}  // namespace wetdem
