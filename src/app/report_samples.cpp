// SPDX-License-Identifier: Apache-2.0
// Every sample of a report's series (report_parts.hpp: SampleStore): stored once per run and
// column, float32 with its bytes shuffled into planes and deflated (zlib), base64; the page
// decodes them when the view is zoomed (zoom_script) and redraws the visible range at full
// resolution.
#include <zlib.h>

#include <cmath>
#include <cstring>

#include "epclutch/io/errors.hpp"
#include <fmt/format.h>

#include "report_parts.hpp"

namespace epclutch::app::report_parts {
namespace {

std::string base64(const unsigned char* p, std::size_t n) {
  static constexpr char kDigits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const unsigned v = (static_cast<unsigned>(p[i]) << 16) | (i + 1 < n ? static_cast<unsigned>(p[i + 1]) << 8 : 0u) |
                       (i + 2 < n ? static_cast<unsigned>(p[i + 2]) : 0u);
    out += kDigits[(v >> 18) & 63];
    out += kDigits[(v >> 12) & 63];
    out += i + 1 < n ? kDigits[(v >> 6) & 63] : '=';
    out += i + 2 < n ? kDigits[v & 63] : '=';
  }
  return out;
}

//! float32 values, their bytes in four planes (the sign and exponent bytes of neighbours alike:
//! deflate finds them), deflated with a zlib header (the page's DecompressionStream("deflate")).
std::string pack(const std::vector<double>& y, double scale) {
  const std::size_t n = y.size();
  std::vector<unsigned char> planes(4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const float f = static_cast<float>(y[i] * scale);
    unsigned char b[4];
    std::memcpy(b, &f, 4);  // little-endian on every platform the product supports (README)
    for (std::size_t k = 0; k < 4; ++k) planes[k * n + i] = b[k];
  }
  uLongf size = compressBound(static_cast<uLong>(planes.size()));
  std::vector<unsigned char> z(size);
  if (compress2(z.data(), &size, planes.data(), static_cast<uLong>(planes.size()), 6) != Z_OK) {
    throw io::SimulationFailure("report: cannot compress the samples (zlib)");
  }
  return base64(z.data(), size);
}

}  // namespace

std::string SampleStore::time(std::size_t run, const std::vector<double>& t) {
  const std::string id = fmt::format("t{}", run);
  if (blobs_.contains(id)) return id;
  // a uniform grid (every sampled run) is its start and step; a log's own times are stored
  const std::size_t n = t.size();
  const double dt = n > 1 ? (t.back() - t.front()) / static_cast<double>(n - 1) : 0.0;
  bool uniform = n > 1 && dt > 0.0;
  for (std::size_t i = 0; uniform && i < n; ++i) {
    uniform = std::abs(t[i] - (t.front() + static_cast<double>(i) * dt)) <= 1e-6 * dt;
  }
  if (uniform) {
    blobs_[id] = {{"t0", t.front()}, {"dt", dt}, {"n", n}};
  } else {
    blobs_[id] = {{"data", pack(t, 1.0)}, {"n", n}};
  }
  return id;
}

std::string SampleStore::series(const std::vector<double>& y, double scale) {
  const std::string id = fmt::format("s{}", blobs_.size());
  blobs_[id] = {{"data", pack(y, scale)}, {"n", y.size()}};
  return id;
}

namespace {
//! Text for Plotly's pseudo-HTML: no tag can open ('<' and '>' as entities, and '&'); Plotly
//! decodes these three, not &quot;.
std::string plotly_escape(const std::string& s) {
  std::string o;
  for (const char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}
}  // namespace

void escape_plotly_text(json& j) {
  static constexpr std::string_view kText[] = {"name", "text", "hovertext", "title", "legendgrouptitle"};
  auto is_text = [](std::string_view key) {
    for (const auto k : kText) {
      if (k == key) return true;
    }
    return false;
  };
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (is_text(it.key()) && it->is_string()) {
        *it = plotly_escape(it->get<std::string>());
      } else if (is_text(it.key()) && it->is_array()) {
        for (auto& e : *it) {
          if (e.is_string()) e = plotly_escape(e.get<std::string>());
        }
      } else {
        escape_plotly_text(*it);
      }
    }
  } else if (j.is_array()) {
    for (auto& e : j) escape_plotly_text(e);
  }
}

std::string script_json(const json& j) {
  std::string s = j.dump();
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    if (c == '<') {
      out += "\\u003c";  // inside a JSON string (the only place '<' can be): "</script>" and "<!--" cannot reach the HTML parser
    } else {
      out += c;
    }
  }
  return out;
}

std::string zoom_script(std::size_t max_points) {
  // On a zoom, each series with "meta.full" is redrawn from every sample in the visible range (a
  // min/max envelope of them where more than max_points are visible); on a reset, the whole
  // run's envelope again. window.epclutchRedraws counts the redraws (the browser test waits on
  // it). Nothing is fetched: the samples are in the page.
  return fmt::format(R"JS(
const EPCLUTCH_MAX_POINTS = {};
const epclutchDecoded = {{}};
async function epclutchSamples(id) {{
  if (epclutchDecoded[id]) return epclutchDecoded[id];
  const s = EPCLUTCH_SAMPLES[id];
  let v;
  if (s.data === undefined) {{
    v = new Float64Array(s.n);
    for (let i = 0; i < s.n; ++i) v[i] = s.t0 + i * s.dt;
  }} else {{
    const bin = Uint8Array.from(atob(s.data), c => c.charCodeAt(0));
    const stream = new Blob([bin]).stream().pipeThrough(new DecompressionStream('deflate'));
    const planes = new Uint8Array(await new Response(stream).arrayBuffer());
    const bytes = new Uint8Array(4 * s.n);
    for (let k = 0; k < 4; ++k) for (let i = 0; i < s.n; ++i) bytes[4 * i + k] = planes[k * s.n + i];
    v = new Float32Array(bytes.buffer);
  }}
  return (epclutchDecoded[id] = v);
}}
function epclutchEnvelope(t, y, a, b, max) {{
  const xs = [], ys = [];
  const n = b - a, buckets = Math.max(1, Math.floor(max / 4));
  for (let k = 0; k < buckets; ++k) {{
    const lo = a + Math.floor(k * n / buckets), hi = a + Math.floor((k + 1) * n / buckets);
    if (lo >= hi) continue;
    let imin = lo, imax = lo;
    for (let i = lo; i < hi; ++i) {{ if (y[i] < y[imin]) imin = i; if (y[i] > y[imax]) imax = i; }}
    let last = -1;
    for (const i of [lo, Math.min(imin, imax), Math.max(imin, imax), hi - 1]) if (i > last) {{ xs.push(t[i]); ys.push(y[i]); last = i; }}
  }}
  return [xs, ys];
}}
function epclutchFirst(t, x) {{ let lo = 0, hi = t.length; while (lo < hi) {{ const m = (lo + hi) >> 1; if (t[m] < x) lo = m + 1; else hi = m; }} return lo; }}
function epclutchZoom(id) {{
  const gd = document.getElementById(id);
  const whole = gd.data.map(d => [d.x, d.y]);
  let busy = Promise.resolve();
  gd.on('plotly_relayout', ev => {{
    let range = null;
    if (ev['xaxis.range[0]'] !== undefined) range = [ev['xaxis.range[0]'], ev['xaxis.range[1]']];
    else if (ev['xaxis.range'] !== undefined) range = ev['xaxis.range'];
    else if (!ev['xaxis.autorange']) return;
    busy = busy.then(async () => {{
      const idx = [], xs = [], ys = [];
      for (let i = 0; i < gd.data.length; ++i) {{
        const full = gd.data[i].meta && gd.data[i].meta.full;
        if (!full) continue;
        idx.push(i);
        if (range === null) {{ xs.push(whole[i][0]); ys.push(whole[i][1]); continue; }}
        const t = await epclutchSamples(full.t), y = await epclutchSamples(full.y);
        const a = Math.max(0, epclutchFirst(t, range[0]) - 1), b = Math.min(t.length, epclutchFirst(t, range[1]) + 1);
        if (b - a <= EPCLUTCH_MAX_POINTS) {{ xs.push(Array.from(t.subarray(a, b))); ys.push(Array.from(y.subarray(a, b))); }}
        else {{ const [ex, ey] = epclutchEnvelope(t, y, a, b, EPCLUTCH_MAX_POINTS); xs.push(ex); ys.push(ey); }}
      }}
      if (idx.length > 0) await Plotly.restyle(gd, {{x: xs, y: ys}}, idx);
      window.epclutchRedraws = (window.epclutchRedraws || 0) + 1;
    }}).catch(e => console.error('epclutch report: cannot redraw the zoom:', e));
  }});
}}
)JS",
                     max_points);
}

}  // namespace epclutch::app::report_parts
