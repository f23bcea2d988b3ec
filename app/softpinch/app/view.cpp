#include "softpinch/app/view.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "softpinch/contact.hpp"
#include "softpinch/kinematics.hpp"
#include "softpinch/observables.hpp"
#include "softpinch/io/csv.hpp"
#include "softpinch/io/number_format.hpp"
#include "softpinch/io/output_file.hpp"
#include "softpinch/io/output_folder.hpp"
#include "softpinch/app/view_template.hpp"

namespace softpinch::app {

namespace {

constexpr std::string_view kDataMarker = "/*@SOFTPINCH_VIEW_DATA@*/";

std::string template_text() {
  std::string s;
  for (std::size_t i = 0; i < view_template::kChunkCount; ++i) s += view_template::kChunks[i];
  return s;
}

std::string read_text(const std::filesystem::path& path, const char* what_for) {
  if (const auto why = io::special_file_refusal(path)) throw ViewError(*why + ": " + what_for);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (!std::filesystem::exists(path))
      throw ViewError(path.string() + " not found: " + what_for);
    throw ViewError("cannot read " + path.string());
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw ViewError("cannot read " + path.string());
  return ss.str();
}

// trajectory.csv: the columns a view needs, by name.
std::vector<ViewSample> read_trajectory(const std::filesystem::path& path) {
  const std::string text = read_text(path, "run `softpinch simulate --out DIR` first");
  std::size_t pos = 0;
  auto next_line = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    line = std::string_view(text).substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = end + 1;
    return true;
  };
  auto split = [](std::string_view line) {
    std::vector<std::string_view> cells;
    std::size_t b = 0;
    while (true) {
      const std::size_t e = line.find(',', b);
      cells.push_back(line.substr(b, e == std::string_view::npos ? std::string_view::npos : e - b));
      if (e == std::string_view::npos) break;
      b = e + 1;
    }
    return cells;
  };
  std::string_view line;
  if (!next_line(line)) throw ViewError(path.string() + ": empty file; expected the header of docs/outputs.md");
  const auto header = split(line);
  static constexpr std::array<const char*, 14> kNames = {"t",      "q11",    "q20",    "q21",       "x",     "y",
                                                         "z",      "quat_w", "quat_x", "quat_y",    "quat_z",
                                                         "spin_rate", "M_hat", "E"};
  std::array<std::size_t, kNames.size()> col{};
  for (std::size_t k = 0; k < kNames.size(); ++k) {
    const auto it = std::find(header.begin(), header.end(), std::string_view(kNames[k]));
    if (it == header.end()) throw ViewError(path.string() + ": no column '" + kNames[k] + "' (docs/outputs.md)");
    col[k] = std::size_t(it - header.begin());
  }
  std::vector<ViewSample> out;
  long row = 1;
  while (next_line(line)) {
    ++row;
    if (line.empty()) continue;
    const auto cells = split(line);
    if (cells.size() != header.size())
      throw ViewError(path.string() + ": row " + std::to_string(row) + " has " + std::to_string(cells.size()) +
                      " cells, the header " + std::to_string(header.size()));
    std::array<double, kNames.size()> v{};
    for (std::size_t k = 0; k < kNames.size(); ++k) {
      const std::string_view c = cells[col[k]];
      const auto [p, ec] = std::from_chars(c.data(), c.data() + c.size(), v[k]);
      if (ec != std::errc() || p != c.data() + c.size()) {
        // nan and inf are what the writer prints for non-finite values.
        if (c == "nan" || c == "-nan" || c == "inf" || c == "-inf") v[k] = std::nan("");
        else throw ViewError(path.string() + ": row " + std::to_string(row) + ", column '" + kNames[k] + "': '" +
                             std::string(c) + "' is not a number");
      }
    }
    ViewSample s;
    s.t = v[0];
    s.q << v[1], v[2], v[3];
    s.x << v[4], v[5], v[6];
    s.quat << v[7], v[8], v[9], v[10];
    s.spin_rate = v[11];
    s.M_hat = v[12];
    s.energy = v[13];
    if (!out.empty() && !(s.t >= out.back().t))
      throw ViewError(path.string() + ": row " + std::to_string(row) + ": t does not increase");
    out.push_back(s);
  }
  if (out.empty()) throw ViewError(path.string() + ": no rows");
  return out;
}

// Shortest text of v to `digits` significant digits; null for a non-finite value.
void put_number(std::string& out, double v, int digits) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  io::append_digits(out, v, digits);
}

// The page's name for each margin of contact_margins, and whose contact it is.
struct MarginInfo {
  const char* name;
  int contact;
};
constexpr std::array<MarginInfo, kNumMargins> kMargins = {{{"Δx1", 1},
                                                            {"Δx2", 2},
                                                            {"r1 − Δx1", 1},
                                                            {"r2 − Δx2", 2},
                                                            {"h/2 − Y1", 1},
                                                            {"h/2 + Y1", 1},
                                                            {"h/2 − Y2", 2},
                                                            {"h/2 + Y2", 2},
                                                            {"d/2 − Z1", 1},
                                                            {"d/2 + Z1", 1},
                                                            {"d/2 − Z2", 2},
                                                            {"d/2 + Z2", 2},
                                                            {"cos θ1", 1},
                                                            {"cos θ2", 2}}};


struct Failure {
  int margin = -1;       // index into contact_margins; -1 when none is named
  int contact = 0;
  std::string text;      // the sentence the page shows
};

// Which condition of MODEL.md §4 ended a failed run, from its last state.
Failure name_failure(const ViewRun& run, const ContactGeometry<double>& c) {
  Failure f;
  const std::string& st = run.status;
  if (st == "held") return f;
  const double t = std::isfinite(run.t_stop) ? run.t_stop : run.samples.back().t;
  const std::string at = st + " at t = " + format_digits(t, 6) + " s: ";
  Status status;
  if (st == "contact_lost") status = Status::contact_lost;
  else if (st == "tip_crushed") status = Status::tip_crushed;
  else if (st == "off_face") status = Status::off_face;
  else if (st == "past_rim") status = Status::past_rim;
  else {
    f.text = at + (run.status_detail.empty() ? std::string("the run stopped here") : run.status_detail);
    return f;
  }
  const auto g = contact_margins(run.params, c);
  for (int j = 0; j < kNumMargins; ++j)
    if (Margins::status_of(j) == status && (f.margin < 0 || g[j] < g[f.margin])) f.margin = j;
  const int i = kMargins[f.margin].contact;
  f.contact = i;
  const Parameters& p = run.params;
  const std::string is = std::to_string(i);
  const std::string margin = " (margin " + std::string(kMargins[f.margin].name) + " = " + format_digits(g[f.margin], 3) + ")";
  switch (status) {
    case Status::contact_lost:
      f.text = at + "contact " + is + " lost: tip " + is + "'s compression Δx" + is + " fell to 0" + margin;
      break;
    case Status::tip_crushed:
      f.text = at + "tip " + is + " crushed: Δx" + is + " reached r" + is + " = " +
               format_digits(1e3 * (i == 1 ? p.r1 : p.r2), 4) + " mm" + margin;
      break;
    case Status::off_face: {
      const bool y = f.margin < 8;
      const bool plus = (f.margin % 2) == 0;
      const double half = 0.5 * (y ? p.h : p.d);
      f.text = at + "contact " + is + " ran off its face at the edge " + (y ? "Y" : "Z") + is + " = " +
               (plus ? "+" : "−") + (y ? "h/2" : "d/2") + " = " + (plus ? "+" : "−") + format_digits(1e3 * half, 4) +
               " mm" + margin;
      break;
    }
    default:
      f.text = at + "contact " + is + " reached the rim of tip " + is + ": θ" + is + " = " +
               format_fixed(rim_angle_deg(i == 1 ? c.cos_rim1 : c.cos_rim2), 2) + "°" + margin;
      break;
  }
  return f;
}

template <class V>
void put_vec(std::string& out, const V& v, int digits) {
  for (int k = 0; k < v.size(); ++k) {
    put_number(out, v[k], digits);
    out += ',';
  }
}

// The samples a page shows: every stride-th, and always the last (a failure is shown).
std::vector<std::size_t> frame_picks(std::size_t n, std::size_t max_frames, std::size_t& stride) {
  max_frames = std::max<std::size_t>(max_frames, 2);
  stride = n <= max_frames ? 1 : (n - 1 + max_frames - 2) / (max_frames - 1);
  std::vector<std::size_t> picks;
  for (std::size_t i = 0; i < n; i += stride) picks.push_back(i);
  if (!picks.empty() && picks.back() != n - 1) picks.push_back(n - 1);
  return picks;
}

Failure last_failure(const ViewRun& run) {
  FingerKinematics<double> k;
  ContactGeometry<double> c;
  const ViewSample& last = run.samples.back();
  compute_finger_kinematics(run.params, last.q, k);
  compute_contact_geometry(run.params, k, Configuration<double>{last.q, last.x, last.quat}, c);
  return name_failure(run, c);
}

}  // namespace

bool viewer_available() { return view_template::kChunkCount > 0; }

std::string viewer_missing_reason() { return view_template::kMissingReason; }

ViewSample view_sample(const Model& m, double t, const StateVector<double>& y, Workspace<double>& ws) {
  const Observables o = observe(m, y, ws);
  ViewSample s;
  s.t = t;
  s.q = o.q;
  s.x = o.x;
  s.quat = o.quat;
  s.spin_rate = o.spin_rate;
  s.M_hat = o.M_hat;
  s.energy = o.energy;
  return s;
}

ViewRun read_view_run(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir))
    throw ViewError(dir.string() + " is not a folder: give the output folder of `softpinch simulate`");
  const std::filesystem::path summary_path = dir / "summary.json";
  const std::string text = read_text(summary_path, "run `softpinch simulate --out DIR` first");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw ViewError(summary_path.string() + ": not JSON (" + e.what() + ")");
  }
  auto need = [&](const char* key) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(key)) throw ViewError(summary_path.string() + ": no key '" + key + "'");
    return j.at(key);
  };
  ViewRun run;
  try {
    run.status = need("status").get<std::string>();
    if (j.contains("t_end") && j["t_end"].is_number()) run.t_stop = j["t_end"].get<double>();
    const auto& params = need("parameters");
    for (const ParameterInfo& info : parameter_table()) {
      const auto it = params.find(std::string(info.name));
      if (it == params.end()) continue;
      if (!it->is_number())
        throw ViewError(summary_path.string() + ": parameters." + std::string(info.name) + " = " + it->dump() +
                        ": allowed is a number");
      run.params.*info.member = it->get<double>();
    }
    // The view draws from these numbers: they must be a model's (a negative length is not).
    try {
      validate(run.params);
    } catch (const InvalidValue& e) {
      throw ViewError(summary_path.string() + ": parameters: " + e.what());
    }
    // summary.json writes a non-finite number as the string "nan", "inf" or "-inf".
    auto number = [](const nlohmann::json& v) {
      return v.is_number() ? v.get<double>() : std::nan("");
    };
    const auto& dxd = need("desired_compression");
    run.dxd1 = number(dxd.at(0));
    run.dxd2 = number(dxd.at(1));
    const std::string scenario = j.value("scenario", std::string());
    run.title = "softpinch simulate " + (scenario.empty() ? dir.filename().string() : scenario);
    if (j.contains("overrides") && j["overrides"].is_array())
      for (const auto& o : j["overrides"]) run.overrides.push_back(o.get<std::string>());
    if (j.contains("failure_message") && j["failure_message"].is_string())
      run.status_detail = j["failure_message"].get<std::string>();
    if (run.status_detail.empty() && j.contains("failed_check") && j["failed_check"].is_string() &&
        j["failed_check"].get<std::string>() != "none")
      run.status_detail = "check " + j["failed_check"].get<std::string>() + " failed";
  } catch (const nlohmann::json::exception& e) {
    throw ViewError(summary_path.string() + ": " + e.what());
  }
  run.samples = read_trajectory(dir / "trajectory.csv");
  return run;
}

std::string view_data_json(const ViewRun& run, const ViewOptions& opt) {
  if (run.samples.empty()) throw ViewError("a view needs at least one sample of the run");
  const Parameters& p = run.params;
  const std::size_t n = run.samples.size();
  std::size_t stride = 1;
  const std::vector<std::size_t> picks = frame_picks(n, opt.max_frames, stride);

  // Every frame's geometry, from the core library's kinematics.
  enum Series { t, x01, x02, a1, a2, w2, xc1, xc2, x, quat, dx1, dx2, Y1, Z1, Y2, Z2, rim1, rim2, spin, M_hat, E, kCount };
  static constexpr std::array<const char*, kCount> kSeriesNames = {
      "t",  "x01", "x02", "a1", "a2", "w2", "xc1", "xc2", "x",    "quat",  "dx1",
      "dx2", "Y1", "Z1",  "Y2", "Z2", "rim1", "rim2", "spin", "M_hat", "E"};
  std::array<std::string, kCount> s;
  for (auto& str : s) str.reserve(picks.size() * 12);
  FingerKinematics<double> k;
  ContactGeometry<double> c;
  double max_rim1 = 0, max_rim2 = 0;
  double max_abs_spin = 0;
  for (std::size_t pi = 0; pi < picks.size(); ++pi) {
    const ViewSample& v = run.samples[picks[pi]];
    compute_finger_kinematics(p, v.q, k);
    const Configuration<double> X{v.q, v.x, v.quat};
    compute_contact_geometry(p, k, X, c);
    const double r1 = rim_angle_deg(c.cos_rim1), r2 = rim_angle_deg(c.cos_rim2);
    put_number(s[t], v.t, 9);
    s[t] += ',';
    put_vec(s[x01], k.x01, 7);
    put_vec(s[x02], k.x02, 7);
    put_vec(s[a1], k.a1, 7);
    put_vec(s[a2], k.a2, 7);
    put_vec(s[w2], k.w2_q21, 7);
    put_vec(s[xc1], c.xc1, 7);
    put_vec(s[xc2], c.xc2, 7);
    put_vec(s[x], v.x, 7);
    put_vec(s[quat], v.quat, 7);
    const std::array<std::pair<double, int>, 11> scalars = {{{c.dx1, 7}, {c.dx2, 7}, {c.Y1, 7}, {c.Z1, 7},
                                                            {c.Y2, 7}, {c.Z2, 7}, {r1, 6}, {r2, 6},
                                                            {v.spin_rate, 6}, {v.M_hat, 7}, {v.energy, 10}}};
    for (int q = 0; q < 11; ++q) {
      put_number(s[dx1 + q], scalars[q].first, scalars[q].second);
      s[dx1 + q] += ',';
    }
    if (std::isfinite(r1)) max_rim1 = std::max(max_rim1, r1);
    if (std::isfinite(r2)) max_rim2 = std::max(max_rim2, r2);
    if (std::isfinite(v.spin_rate)) max_abs_spin = std::max(max_abs_spin, std::abs(v.spin_rate));
  }
  const Failure failure = last_failure(run);

  nlohmann::json meta;
  meta["format"] = "softpinch-view 1";
  meta["title"] = run.title;
  meta["overrides"] = run.overrides;
  meta["status"] = run.status;
  meta["held"] = run.status == "held";
  meta["t_end"] = run.samples.back().t;
  meta["t_stop"] = std::isfinite(run.t_stop) ? run.t_stop : run.samples.back().t;
  meta["samples"] = n;
  meta["frames"] = picks.size();
  meta["stride"] = stride;
  if (failure.text.empty()) meta["failure"] = nullptr;
  else
    meta["failure"] = {{"text", failure.text},
                       {"margin", failure.margin >= 0 ? kMargins[failure.margin].name : ""},
                       {"contact", failure.contact}};
  meta["params"] = {{"l11", p.l11}, {"l21", p.l21}, {"L", p.L},   {"r0", p.r0}, {"r1", p.r1}, {"r2", p.r2},
                    {"l1", p.l1},   {"l2", p.l2},   {"h", p.h},   {"d", p.d},   {"M", p.M},   {"g", p.g}};
  meta["dxd"] = {run.dxd1, run.dxd2};
  meta["max_rim_deg"] = {max_rim1, max_rim2};
  meta["max_abs_spin"] = max_abs_spin;

  std::string out;
  std::size_t total = 64;
  for (const auto& str : s) total += str.size() + 16;
  out.reserve(total + 4096);
  out += "{\"meta\":";
  out += meta.dump();
  out += ",\"series\":{";
  for (int q = 0; q < kCount; ++q) {
    if (q) out += ',';
    out += '"';
    out += kSeriesNames[q];
    out += "\":[";
    std::string& str = s[q];
    if (!str.empty()) str.pop_back();  // the last ','
    out += str;
    out += ']';
  }
  out += "}}";
  // Inside <script>: no '<' may appear (JSON allows it only in strings, where \u003c means the same).
  std::string safe;
  safe.reserve(out.size());
  for (char ch : out) {
    if (ch == '<') safe += "\\u003c";
    else safe += ch;
  }
  return safe;
}

std::string view_html(const ViewRun& run, const ViewOptions& opt) {
  if (!viewer_available()) throw ViewError(viewer_missing_reason());
  std::string page = template_text();
  const std::size_t at = page.find(kDataMarker);
  if (at == std::string::npos || page.find(kDataMarker, at + 1) != std::string::npos)
    throw ViewError("the viewer's page template has no single data marker (rebuild softpinch)");
  page.replace(at, kDataMarker.size(), view_data_json(run, opt));
  return page;
}

ViewResult write_view(const ViewRun& run, const std::filesystem::path& file, const ViewOptions& opt) {
  if (!viewer_available()) throw ViewError(viewer_missing_reason());
  ViewResult r;
  r.file = file;
  r.samples = run.samples.size();
  const std::string page = view_html(run, opt);
  r.frames = frame_picks(r.samples, opt.max_frames, r.stride).size();
  r.bytes = page.size();
  r.failure = last_failure(run).text;
  const std::filesystem::path parent = file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
  const io::OutputFolder folder(parent);
  io::AtomicFile out(file);
  out.write(page);
  out.commit();
  return r;
}

ViewResult write_view(const std::filesystem::path& dir, const std::filesystem::path& file, const ViewOptions& opt) {
  if (!viewer_available()) throw ViewError(viewer_missing_reason());
  const ViewRun run = read_view_run(dir);
  return write_view(run, file.empty() ? dir / "view.html" : file, opt);
}

}  // namespace softpinch::app
