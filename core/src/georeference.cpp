// OpenDRIVE <geoReference> with PROJ (proj.h) and pugixml. The only translation unit of core
// that includes either.
#include "dgkit/core/georeference.hpp"

#include <proj.h>

#include <algorithm>
#include <pugixml.hpp>

#include "dgkit/core/error.hpp"
#include "dgkit/core/fs.hpp"
#include "dgkit/core/text.hpp"

namespace dgkit {

namespace {

bool has_param(const std::string& s, const char* key) {
  return s.find(std::string("+") + key + "=") != std::string::npos ||
         s.find(std::string("+") + key + " ") != std::string::npos || s.ends_with(std::string("+") + key);
}

// CARLA's defaults for a string that names no projection or no ellipsoid.
std::string with_defaults(std::string s) {
  if (!has_param(s, "proj")) s = "+proj=tmerc " + s;
  if (!has_param(s, "ellps") && !has_param(s, "datum") && !has_param(s, "a") && !has_param(s, "R"))
    s += " +ellps=WGS84";
  if (!has_param(s, "type")) s += " +type=crs";
  return s;
}

}  // namespace

struct GeoReference::Impl {
  PJ_CONTEXT* ctx = nullptr;
  PJ* pj = nullptr;
  ~Impl() {
    if (pj != nullptr) proj_destroy(pj);
    if (ctx != nullptr) proj_context_destroy(ctx);
  }
};

GeoReference::GeoReference(const std::string& definition, const std::string& file)
    : definition_(with_defaults(std::string(text::trim(definition)))), impl_(std::make_unique<Impl>()) {
  impl_->ctx = proj_context_create();
  if (impl_->ctx == nullptr) throw DataError(file, 0, "<geoReference>: PROJ: cannot create a context");
  proj_log_level(impl_->ctx, PJ_LOG_NONE);
  const auto fail = [&](const char* what) {
    const int err = proj_context_errno(impl_->ctx);
    throw DataError(
        file, 0,
        std::string("<geoReference> '") + std::string(text::trim(definition)) + "': " + what +
            (err != 0 ? std::string(" (PROJ: ") + proj_context_errno_string(impl_->ctx, err) + ")" : std::string()));
  };
  PJ* raw = proj_create_crs_to_crs(impl_->ctx, definition_.c_str(), "EPSG:4326", nullptr);
  if (raw == nullptr) fail("not a projection PROJ can invert to WGS84");
  impl_->pj = proj_normalize_for_visualization(impl_->ctx, raw);  // lon, lat order
  proj_destroy(raw);
  if (impl_->pj == nullptr) fail("not a projection PROJ can invert to WGS84");
}

GeoReference::~GeoReference() = default;
GeoReference::GeoReference(GeoReference&&) noexcept = default;
GeoReference& GeoReference::operator=(GeoReference&&) noexcept = default;

GeoPoint GeoReference::to_wgs84(double x, double y) const {
  const PJ_COORD c = proj_trans(impl_->pj, PJ_FWD, proj_coord(x, y, 0.0, 0.0));
  return {c.xy.y, c.xy.x, 0.0};
}

std::int64_t line_of_offset(const std::string& text, std::ptrdiff_t offset) {
  const auto end = text.begin() + std::clamp<std::ptrdiff_t>(offset, 0, static_cast<std::ptrdiff_t>(text.size()));
  return 1 + std::count(text.begin(), end, '\n');
}

std::optional<std::string> read_opendrive_georeference(const std::filesystem::path& xodr) {
  const std::string file = xodr.string();
  if (!std::filesystem::is_regular_file(xodr)) throw DataError(file, 0, "no such OpenDRIVE file");
  const std::string body = read_file(xodr);
  pugi::xml_document doc;
  const pugi::xml_parse_result r = doc.load_buffer(body.data(), body.size());
  if (!r) throw DataError(file, line_of_offset(body, r.offset), std::string("OpenDRIVE XML: ") + r.description());
  const pugi::xml_node root = doc.child("OpenDRIVE");
  if (!root) throw DataError(file, 0, "not an OpenDRIVE file (no <OpenDRIVE> root element)");
  const std::string ref(text::trim(root.child("header").child("geoReference").text().get()));
  if (ref.empty()) return std::nullopt;
  return ref;
}

}  // namespace dgkit
