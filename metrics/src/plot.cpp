#include "dgkit/metrics/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "plot_cairo.hpp"

namespace dgkit::metrics::plot {

namespace detail {

namespace {

constexpr const char* kFont = "DejaVu Sans";

cairo_status_t append_bytes(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::vector<std::uint8_t>*>(closure);
  out->insert(out->end(), data, data + length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

void text(cairo_t* cr, const std::string& s, double x, double y, double size, double ax, double ay, bool bold,
          double angle) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  cairo_move_to(cr, -e.x_bearing - ax * e.width, -e.y_bearing - ay * e.height);
  cairo_show_text(cr, s.c_str());
  cairo_restore(cr);
}

double text_width(cairo_t* cr, const std::string& s, double size) {
  cairo_select_font_face(cr, kFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return e.x_advance;
}

std::vector<std::uint8_t> to_png(cairo_surface_t* s) {
  std::vector<std::uint8_t> out;
  cairo_surface_flush(s);
  if (cairo_surface_write_to_png_stream(s, append_bytes, &out) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("cairo: PNG encoding failed");
  return out;
}

Surface new_surface(int w, int h) {
  Surface s(cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h));
  if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error("cairo: cannot create a " + std::to_string(w) + "x" + std::to_string(h) + " surface");
  return s;
}

Surface image_surface(const Image& img) {
  Surface s = new_surface(img.width, img.height);
  cairo_surface_flush(s.get());
  unsigned char* data = cairo_image_surface_get_data(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  for (int v = 0; v < img.height; ++v) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + static_cast<std::ptrdiff_t>(v) * stride);
    const std::uint8_t* src = img.bgr.data() + static_cast<std::size_t>(v) * img.width * 3;
    for (int u = 0; u < img.width; ++u)
      row[u] = (std::uint32_t{src[3 * u + 2]} << 16) | (std::uint32_t{src[3 * u + 1]} << 8) | src[3 * u];
  }
  cairo_surface_mark_dirty(s.get());
  return s;
}

Range range_of(const Chart& c) {
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (const auto& s : c.series) {
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
      if (i < s.lo.size() && std::isfinite(s.lo[i])) y0 = std::min(y0, s.lo[i]);
      if (i < s.hi.size() && std::isfinite(s.hi[i])) y1 = std::max(y1, s.hi[i]);
    }
  }
  if (c.bars) {
    x0 = -0.5;
    x1 = static_cast<double>(c.categories.size()) - 0.5;
  }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  for (double h : c.hlines)
    if (std::isfinite(h)) y0 = std::min(y0, h), y1 = std::max(y1, h);
  if (!std::isfinite(y0)) y0 = 0, y1 = 1;
  if (!c.bars) {  // markers at the ends stay inside the frame (a range starting at 0 keeps 0)
    const double pad = 0.02 * (x1 - x0);
    x0 = x0 >= 0 && x0 - pad < 0 ? 0.0 : x0 - pad;
    x1 += pad;
  }
  y1 += 0.03 * (y1 - y0);
  if (c.y_from_zero) y0 = std::min(y0, 0.0), y1 = std::max(y1, 0.0);
  if (x1 - x0 < 1e-12) x0 -= 0.5, x1 += 0.5;
  if (y1 - y0 < 1e-12) y0 -= 0.5, y1 += 0.5;
  return {x0, x1, y0, y1};
}

}  // namespace detail

namespace {

// Ticks of [lo, hi] that fall inside it.
std::vector<double> ticks_inside(double lo, double hi) {
  std::vector<double> out;
  for (double t : nice_ticks(lo, hi))
    if (t >= lo - 1e-9 && t <= hi + 1e-9) out.push_back(t);
  return out;
}

// Widens the range of the axis with fewer pixels per metre so both scales match.
void equalize_aspect(Layout& L) {
  const double sx = (L.right - L.left) / (L.xmax - L.xmin), sy = (L.bottom - L.top) / (L.ymax - L.ymin);
  if (sx > sy) {
    const double span = (L.right - L.left) / sy, mid = (L.xmin + L.xmax) / 2;
    L.xmin = mid - span / 2;
    L.xmax = mid + span / 2;
    L.xticks = ticks_inside(L.xmin, L.xmax);
  } else {
    const double span = (L.bottom - L.top) / sx, mid = (L.ymin + L.ymax) / 2;
    L.ymin = mid - span / 2;
    L.ymax = mid + span / 2;
    L.yticks = ticks_inside(L.ymin, L.ymax);
  }
}

}  // namespace

Rgb palette(std::size_t i) {
  static const Rgb kColours[] = {{0.000, 0.447, 0.698}, {0.835, 0.369, 0.000}, {0.000, 0.620, 0.451},
                                 {0.800, 0.475, 0.655}, {0.337, 0.706, 0.914}, {0.902, 0.624, 0.000},
                                 {0.941, 0.894, 0.259}, {0.0, 0.0, 0.0}};
  return kColours[i % std::size(kColours)];
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!std::isfinite(lo) || !std::isfinite(hi) || target < 1) return {};
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo < 1e-12) {
    lo -= 0.5;
    hi += 0.5;
  }
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  const double first = std::floor(lo / step + 1e-9) * step;
  const double last = std::ceil(hi / step - 1e-9) * step;
  std::vector<double> t;
  for (double k = 0;; ++k) {
    double v = first + k * step;
    if (std::abs(v) < step * 1e-9) v = 0;
    t.push_back(v);
    if (v >= last - step * 1e-9) break;
  }
  return t;
}

std::string tick_label(double v, double step) {
  int digits = 0;
  if (step > 0 && step < 1) digits = static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  if (step > 0 && std::abs(step * std::pow(10.0, digits) - std::round(step * std::pow(10.0, digits))) > 1e-6)
    ++digits;  // steps like 0.25
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", digits, std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

Layout layout(const Chart& c, double w, double h) {
  Layout L;
  const detail::Range r = detail::range_of(c);
  L.yticks = nice_ticks(r.y0, r.y1);
  L.xticks = c.bars ? std::vector<double>{} : nice_ticks(r.x0, r.x1);
  L.ymin = L.yticks.front();
  L.ymax = L.yticks.back();
  L.xmin = c.bars ? r.x0 : L.xticks.front();
  L.xmax = c.bars ? r.x1 : L.xticks.back();
  L.left = 70;
  std::size_t longest = 0;
  for (const auto& s : c.series) longest = std::max(longest, s.label.size());
  // Room for the legend: about 7.5 px per character at its 12 px font, plus the swatch.
  const double legend = c.series.empty() ? 0 : std::min(w / 3, 7.5 * static_cast<double>(longest) + 52);
  L.right = w - 20 - legend;
  L.top = c.title.empty() ? 16 : 36;
  L.bottom = h - 50;
  if (c.equal_aspect) equalize_aspect(L);
  return L;
}

std::vector<std::uint8_t> render_chart(const Chart& c) { return render_charts({c}); }

std::vector<std::uint8_t> render_charts(const std::vector<Chart>& charts) {
  int width = 0, height = 0;
  for (const Chart& c : charts) {
    if (c.width < 200 || c.height < 150 || c.width > 8000 || c.height > 8000)
      throw UsageError("plot: size " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                       " outside 200x150 .. 8000x8000 px");
    width = std::max(width, c.width);
    height += c.height;
  }
  if (charts.empty() || height > 8000) throw UsageError("plot: 1 to 8000 px of charts, got " + std::to_string(height));
  detail::Surface s = detail::new_surface(width, height);
  detail::Context cr(cairo_create(s.get()));
  cairo_set_source_rgb(cr.get(), 1, 1, 1);
  cairo_paint(cr.get());
  double y = 0;
  for (const Chart& c : charts) {
    detail::draw_chart(cr.get(), c, 0, y, c.width, c.height);
    y += c.height;
  }
  return detail::to_png(s.get());
}

namespace {
struct Reader {
  const std::vector<std::uint8_t>* data;
  std::size_t pos = 0;
};
cairo_status_t read_bytes(void* closure, unsigned char* out, unsigned int length) {
  auto* r = static_cast<Reader*>(closure);
  if (r->pos + length > r->data->size()) return CAIRO_STATUS_READ_ERROR;
  std::memcpy(out, r->data->data() + r->pos, length);
  r->pos += length;
  return CAIRO_STATUS_SUCCESS;
}
}  // namespace

Image decode_png(const std::vector<std::uint8_t>& png) {
  Reader r{&png};
  detail::Surface s(cairo_image_surface_create_from_png_stream(read_bytes, &r));
  if (cairo_surface_status(s.get()) != CAIRO_STATUS_SUCCESS) throw DataError("decode_png: not a PNG");
  cairo_surface_flush(s.get());
  Image img;
  img.width = cairo_image_surface_get_width(s.get());
  img.height = cairo_image_surface_get_height(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  const unsigned char* data = cairo_image_surface_get_data(s.get());
  img.bgr.resize(static_cast<std::size_t>(img.width) * img.height * 3);
  for (int v = 0; v < img.height; ++v) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + static_cast<std::ptrdiff_t>(v) * stride);
    for (int u = 0; u < img.width; ++u) {
      std::uint8_t* d = img.bgr.data() + (static_cast<std::size_t>(v) * img.width + u) * 3;
      d[0] = static_cast<std::uint8_t>(row[u] & 0xff);
      d[1] = static_cast<std::uint8_t>((row[u] >> 8) & 0xff);
      d[2] = static_cast<std::uint8_t>((row[u] >> 16) & 0xff);
    }
  }
  return img;
}

void write_png(const std::filesystem::path& path, const std::vector<std::uint8_t>& png) {
  write_file_atomic(path, std::span<const std::uint8_t>(png.data(), png.size()));
}

}  // namespace dgkit::metrics::plot
