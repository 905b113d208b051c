// Shading: Lambert with sun and sky ambient, hard shadows (one occlusion ray towards the sun),
// wet surfaces (darker, with a Fresnel reflection ray: buildings or sky), exponential fog, and
// the sky gradient with a sun glow. One code path for 8-ray packets (rtcIntersect8 /
// rtcOccluded8) and single rays (rtcIntersect1 / rtcOccluded1, the benchmark's baseline).
#include <algorithm>
#include <cmath>
#include <limits>

#include "render_shade.hpp"

namespace dgkit::synth::detail {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kSkyDistance = 1000.0f;  // m: how much fog lies in front of the sky
constexpr float kOffset = 0.02f;         // m: secondary rays start this far off the surface

}  // namespace

struct Rays {
  alignas(32) int valid[8];
  Eigen::Vector3f org[8], dir[8];
  float tfar[8];
};

struct HitRec {
  unsigned geom = RTC_INVALID_GEOMETRY_ID, prim = 0;
  float t = kInf;
  Eigen::Vector3f ng = Eigen::Vector3f::Zero();
  bool part = false;  // a moving part (PartScene) rather than the world
};

// A packet's rays after the primary ones: the surfaces these hit, the shadow rays towards the
// sun from there (and which are blocked), the mirror rays of wet horizontal surfaces (and what
// they hit).
struct Bounces {
  Surface surf[8];
  Rays shadow, refl;
  bool in_shadow[8] = {};
  HitRec rhits[8];
};

namespace {

template <bool kPacket>
void intersect(RTCScene scene, const Rays& r, HitRec out[8], bool coherent) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  if (coherent) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  if constexpr (kPacket) {
    alignas(32) RTCRayHit8 rh;
    for (int i = 0; i < 8; ++i) {
      rh.ray.org_x[i] = r.org[i].x();
      rh.ray.org_y[i] = r.org[i].y();
      rh.ray.org_z[i] = r.org[i].z();
      rh.ray.dir_x[i] = r.dir[i].x();
      rh.ray.dir_y[i] = r.dir[i].y();
      rh.ray.dir_z[i] = r.dir[i].z();
      rh.ray.tnear[i] = 0.0f;
      rh.ray.tfar[i] = r.tfar[i];
      rh.ray.time[i] = 0.0f;
      rh.ray.mask[i] = 0xFFFFFFFFu;
      rh.ray.id[i] = static_cast<unsigned>(i);
      rh.ray.flags[i] = 0;
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect8(r.valid, scene, &ctx, &rh);
    for (int i = 0; i < 8; ++i) {
      out[i] = HitRec{};
      if (!r.valid[i] || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) continue;
      out[i].geom = rh.hit.geomID[i];
      out[i].prim = rh.hit.primID[i];
      out[i].t = rh.ray.tfar[i];
      out[i].ng = {rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]};
    }
  } else {
    for (int i = 0; i < 8; ++i) {
      out[i] = HitRec{};
      if (!r.valid[i]) continue;
      alignas(16) RTCRayHit rh;
      rh.ray.org_x = r.org[i].x();
      rh.ray.org_y = r.org[i].y();
      rh.ray.org_z = r.org[i].z();
      rh.ray.dir_x = r.dir[i].x();
      rh.ray.dir_y = r.dir[i].y();
      rh.ray.dir_z = r.dir[i].z();
      rh.ray.tnear = 0.0f;
      rh.ray.tfar = r.tfar[i];
      rh.ray.time = 0.0f;
      rh.ray.mask = 0xFFFFFFFFu;
      rh.ray.id = static_cast<unsigned>(i);
      rh.ray.flags = 0;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      out[i].geom = rh.hit.geomID;
      out[i].prim = rh.hit.primID;
      out[i].t = rh.ray.tfar;
      out[i].ng = {rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z};
    }
  }
}

template <bool kPacket>
void occluded(RTCScene scene, const Rays& r, bool out[8]) {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  if constexpr (kPacket) {
    alignas(32) RTCRay8 ray;
    for (int i = 0; i < 8; ++i) {
      ray.org_x[i] = r.org[i].x();
      ray.org_y[i] = r.org[i].y();
      ray.org_z[i] = r.org[i].z();
      ray.dir_x[i] = r.dir[i].x();
      ray.dir_y[i] = r.dir[i].y();
      ray.dir_z[i] = r.dir[i].z();
      ray.tnear[i] = 0.0f;
      ray.tfar[i] = r.tfar[i];
      ray.time[i] = 0.0f;
      ray.mask[i] = 0xFFFFFFFFu;
      ray.id[i] = static_cast<unsigned>(i);
      ray.flags[i] = 0;
    }
    rtcOccluded8(r.valid, scene, &ctx, &ray);
    for (int i = 0; i < 8; ++i) out[i] = r.valid[i] && ray.tfar[i] < 0.0f;
  } else {
    for (int i = 0; i < 8; ++i) {
      out[i] = false;
      if (!r.valid[i]) continue;
      alignas(16) RTCRay ray;
      ray.org_x = r.org[i].x();
      ray.org_y = r.org[i].y();
      ray.org_z = r.org[i].z();
      ray.dir_x = r.dir[i].x();
      ray.dir_y = r.dir[i].y();
      ray.dir_z = r.dir[i].z();
      ray.tnear = 0.0f;
      ray.tfar = r.tfar[i];
      ray.time = 0.0f;
      ray.mask = 0xFFFFFFFFu;
      ray.id = static_cast<unsigned>(i);
      ray.flags = 0;
      rtcOccluded1(scene, &ctx, &ray);
      out[i] = ray.tfar < 0.0f;
    }
  }
}

Eigen::Vector3f rgb(const Eigen::Vector3d& v) { return v.cast<float>(); }

Surface resolve(const WorldImpl& w, const PartScene* parts, const HitRec& h, const Eigen::Vector3f& org,
                const Eigen::Vector3f& dir) {
  Surface s;
  if (h.part) {
    const Part& p = parts->part(h.prim);
    s.hit = true;
    s.material = static_cast<Material>(static_cast<int>(Material::kPaint) + static_cast<int>(p.material));
    s.object = p.object;
    s.t = h.t;
    s.n = h.ng.normalized();
  } else if (h.geom != RTC_INVALID_GEOMETRY_ID) {
    const Primitive& p = w.primitive(h.geom, h.prim);
    s.hit = true;
    s.material = p.material;
    s.object = p.object;
    s.t = h.t;
    s.n = h.ng.normalized();
  } else if (dir.z() < -1e-6f && org.z() > static_cast<float>(kGroundZ)) {
    s.hit = true;
    s.material = Material::kGround;
    s.t = (static_cast<float>(kGroundZ) - org.z()) / dir.z();
    s.n = Eigen::Vector3f::UnitZ();
  } else {
    return s;
  }
  if (s.n.dot(dir) > 0) s.n = -s.n;
  s.pos = org + s.t * dir;
  return s;
}

}  // namespace

Shader::Shader(const WorldImpl& world, const Style& style, const CameraPose& /*pose*/, const PartScene* parts)
    : w_(world), s_(style), parts_(parts && parts->scene() ? parts : nullptr) {
  sun_ = rgb(style.sun_dir_enu.normalized());
  sun_rgb_ = rgb(style.sun_color) * static_cast<float>(style.sun_intensity);
  zenith_ = rgb(style.sky_zenith);
  horizon_ = rgb(style.sky_horizon);
  const Eigen::Vector3f sky_mean = 0.5f * (zenith_ + horizon_);
  ambient_rgb_ = sky_mean / std::max(1e-3f, sky_mean.mean()) * static_cast<float>(style.ambient);
  fog_rgb_ = rgb(style.fog_color);
  fog_density_ = static_cast<float>(std::max(0.0, style.fog_density));
}

Eigen::Vector3f Shader::sky(const Eigen::Vector3f& dir) const {
  const float e = std::clamp(dir.z(), 0.0f, 1.0f);
  Eigen::Vector3f c = horizon_ + (zenith_ - horizon_) * std::sqrt(e);
  const float cs = std::max(0.0f, dir.dot(sun_));
  const float c2 = cs * cs, c4 = c2 * c2, c12 = c4 * c4 * c4;
  // The disc term is below 1e-8 outside 0.5 degrees of the sun: skip its pow there.
  const float glow = (cs > 0.99f ? 4.0f * std::pow(cs, 2000.0f) : 0.0f) + 0.25f * c12;
  return c + glow * sun_rgb_;
}

Eigen::Vector3f Shader::lambert(const Surface& s, bool lit) const {
  float window = 0.0f;
  const Eigen::Vector3f a = albedo(s, window);
  const float hemi = 0.5f + 0.5f * s.n.z();
  const float ndl = lit ? std::max(0.0f, s.n.dot(sun_)) : 0.0f;
  return Eigen::Vector3f(a.cwiseProduct(ambient_rgb_ * hemi + sun_rgb_ * ndl) + emission(s.material));
}

Eigen::Vector3f Shader::fog(const Eigen::Vector3f& c, float t) const {
  const float f = std::exp(-fog_density_ * t);
  return Eigen::Vector3f(c * f + fog_rgb_ * (1.0f - f));
}

// The nearest hit of each ray in the world and the moving parts (the parts' rays end at the
// world's hit, so a part behind a wall is not seen).
template <bool kPacket>
void Shader::nearest(const Rays& r, HitRec out[8], bool coherent) const {
  intersect<kPacket>(w_.scene(), r, out, coherent);
  if (!parts_) return;
  Rays pr = r;
  for (int i = 0; i < 8; ++i) pr.tfar[i] = std::min(r.tfar[i], out[i].t);
  HitRec ph[8];
  intersect<kPacket>(parts_->scene(), pr, ph, coherent);
  for (int i = 0; i < 8; ++i)
    if (ph[i].geom != RTC_INVALID_GEOMETRY_ID && ph[i].t < out[i].t) out[i] = ph[i], out[i].part = true;
}

// Whether each ray is blocked by the world or a moving part.
template <bool kPacket>
void Shader::blocked(const Rays& r, bool out[8]) const {
  occluded<kPacket>(w_.scene(), r, out);
  if (!parts_) return;
  Rays pr = r;
  bool any = false;
  for (int i = 0; i < 8; ++i) {
    pr.valid[i] = r.valid[i] && !out[i] ? -1 : 0;
    any = any || pr.valid[i];
  }
  if (!any) return;
  bool po[8];
  occluded<kPacket>(parts_->scene(), pr, po);
  for (int i = 0; i < 8; ++i) out[i] = out[i] || po[i];
}

template <bool kPacket>
unsigned Shader::bounce(const Packet& p, Bounces& b) const {
  unsigned rays = 0;
  Rays prim;
  for (int i = 0; i < 8; ++i) {
    prim.valid[i] = p.valid[i];
    prim.org[i] = p.org[i];
    prim.dir[i] = p.dir[i];
    prim.tfar[i] = kInf;
    rays += p.valid[i] ? 1 : 0;
  }
  HitRec hits[8];
  nearest<kPacket>(prim, hits, true);

  Surface* surf = b.surf;
  Rays &shadow = b.shadow, &refl = b.refl;
  bool any_shadow = false, any_refl = false;
  const float wet = static_cast<float>(std::clamp(s_.wet, 0.0, 1.0));
  for (int i = 0; i < 8; ++i) {
    shadow.valid[i] = 0;
    refl.valid[i] = 0;
    if (!p.valid[i]) continue;
    surf[i] = resolve(w_, parts_, hits[i], p.org[i], p.dir[i]);
    if (!surf[i].hit) continue;
    const Eigen::Vector3f o = surf[i].pos + kOffset * surf[i].n;
    if (surf[i].n.dot(sun_) > 0 && sun_rgb_.maxCoeff() > 0) {
      shadow.valid[i] = -1;
      shadow.org[i] = o;
      shadow.dir[i] = sun_;
      shadow.tfar[i] = kInf;
      any_shadow = true;
    }
    if (wet > 0 && wet_response(surf[i].material) > 0 && surf[i].n.z() > 0.7f) {
      refl.valid[i] = -1;
      refl.org[i] = o;
      refl.dir[i] = p.dir[i] - 2.0f * p.dir[i].dot(surf[i].n) * surf[i].n;
      refl.tfar[i] = kInf;
      any_refl = true;
    }
  }
  if (any_shadow) {
    blocked<kPacket>(shadow, b.in_shadow);
    for (int i = 0; i < 8; ++i) rays += shadow.valid[i] ? 1 : 0;
  }
  if (any_refl) {
    nearest<kPacket>(refl, b.rhits, false);
    for (int i = 0; i < 8; ++i) rays += refl.valid[i] ? 1 : 0;
  }
  return rays;
}

Eigen::Vector3f Shader::shade(const Packet& p, int i, const Bounces& b) const {
  const Surface& s = b.surf[i];
  if (!s.hit) return fog(sky(p.dir[i]), kSkyDistance);
  const bool lit = b.shadow.valid[i] && !b.in_shadow[i];
  Eigen::Vector3f c = lambert(s, lit);
  if (b.refl.valid[i]) {
    const Rays& refl = b.refl;
    // Wet: the surface darkens, and reflects what the mirror ray sees (Schlick's Fresnel
    // with a puddle-like base reflectance), plus the sun's highlight.
    const float wet = static_cast<float>(std::clamp(s_.wet, 0.0, 1.0));
    const float k = wet * wet_response(s.material);
    c *= 1.0f - 0.45f * k;
    const float cos_i = std::clamp(-p.dir[i].dot(s.n), 0.0f, 1.0f);
    const float m = 1.0f - cos_i, m2 = m * m;
    const float fresnel = 0.04f + 0.96f * m2 * m2 * m;
    const float r = k * std::clamp(0.08f + fresnel, 0.0f, 1.0f);
    const Surface rs = resolve(w_, parts_, b.rhits[i], refl.org[i], refl.dir[i]);
    Eigen::Vector3f seen;
    if (rs.hit && rs.material != Material::kGround) {
      // One bounce: the reflected surface without its own shadow ray (lit if it faces the sun).
      seen = fog(lambert(rs, true), rs.t);
    } else {
      seen = fog(sky(refl.dir[i]), kSkyDistance);
    }
    c = c * (1.0f - r) + seen * r;
    const float rs_dot = refl.dir[i].dot(sun_);
    if (lit && rs_dot > 0.95f) c += k * sun_rgb_ * 3.0f * std::pow(rs_dot, 300.0f);
  }
  return fog(c, s.t);
}

template <bool kPacket>
unsigned Shader::trace_impl(Packet& p) const {
  Bounces b;
  const unsigned rays = bounce<kPacket>(p, b);
  for (int i = 0; i < 8; ++i)
    if (p.valid[i]) p.color[i] = shade(p, i, b);
  return rays;
}

unsigned Shader::trace(Packet& p) const { return trace_impl<true>(p); }
unsigned Shader::trace_single(Packet& p) const { return trace_impl<false>(p); }

}  // namespace dgkit::synth::detail
