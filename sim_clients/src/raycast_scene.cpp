#include "gs/sim/raycast_scene.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "geometry.h"

namespace gs::sim {

struct RaycastScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  TriangleMesh mesh;
  std::vector<Eigen::Vector3f> normals;  // per triangle, unit

  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
};

namespace {

constexpr int kPacket = 16;

struct PointQueryData {
  const TriangleMesh* mesh;
  ClosestPoint* best;
};

bool closestPointCallback(RTCPointQueryFunctionArguments* args) {
  auto* data = static_cast<PointQueryData*>(args->userPtr);
  const auto& f = data->mesh->faces[args->primID];
  const Eigen::Vector3f p(args->query->x, args->query->y, args->query->z);
  const Eigen::Vector3f q = detail::closestPointOnTriangle(
      p, data->mesh->vertices[f[0]], data->mesh->vertices[f[1]], data->mesh->vertices[f[2]]);
  const float d = (q - p).norm();
  if (d < args->query->radius) {
    args->query->radius = d;
    data->best->distance = d;
    data->best->point = q;
    data->best->triangle = args->primID;
    return true;
  }
  return false;
}

void fillHit(const std::vector<Eigen::Vector3f>& normals, float t, unsigned geom, unsigned prim,
             RayHit& out) {
  if (geom == RTC_INVALID_GEOMETRY_ID) {
    out = RayHit{};
    return;
  }
  out.t = t;
  out.triangle = prim;
  out.normal = normals[prim];
}

}  // namespace

RaycastScene::RaycastScene(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RaycastScene::RaycastScene(RaycastScene&&) noexcept = default;
RaycastScene& RaycastScene::operator=(RaycastScene&&) noexcept = default;
RaycastScene::~RaycastScene() = default;

protocol::Result<RaycastScene> RaycastScene::build(const TriangleMesh& mesh) {
  if (mesh.empty()) return protocol::makeError("scene", "cannot ray-cast an empty mesh");
  const int nv = static_cast<int>(mesh.vertices.size());
  for (const auto& f : mesh.faces) {
    if ((f.array() < 0).any() || (f.array() >= nv).any()) {
      return protocol::makeError("scene", "face index out of range");
    }
  }
  auto impl = std::make_unique<Impl>();
  impl->device = rtcNewDevice(nullptr);
  if (impl->device == nullptr) {
    return protocol::makeError(
        "embree", "rtcNewDevice failed (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  }
  impl->mesh = mesh;
  impl->normals.resize(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) impl->normals[f] = mesh.faceNormal(f);

  impl->scene = rtcNewScene(impl->device);
  rtcSetSceneBuildQuality(impl->scene, RTC_BUILD_QUALITY_HIGH);
  RTCGeometry geom = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                         RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.faces.size()));
  if (vb == nullptr || ib == nullptr) {
    rtcReleaseGeometry(geom);
    return protocol::makeError("embree", "cannot allocate geometry buffers");
  }
  for (int v = 0; v < nv; ++v) std::memcpy(vb + 3 * v, mesh.vertices[v].data(), 3 * sizeof(float));
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) ib[3 * f + k] = static_cast<unsigned>(mesh.faces[f][k]);
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(impl->scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(impl->scene);
  const RTCError err = rtcGetDeviceError(impl->device);
  if (err != RTC_ERROR_NONE) {
    return protocol::makeError("embree", "scene build failed (error " + std::to_string(err) + ")");
  }
  return RaycastScene(std::move(impl));
}

RayHit RaycastScene::intersect(const Ray& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh;
  rh.ray.org_x = ray.origin.x();
  rh.ray.org_y = ray.origin.y();
  rh.ray.org_z = ray.origin.z();
  rh.ray.dir_x = ray.direction.x();
  rh.ray.dir_y = ray.direction.y();
  rh.ray.dir_z = ray.direction.z();
  rh.ray.tnear = ray.t_near;
  rh.ray.tfar = ray.t_far;
  rh.ray.time = 0.f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &ctx, &rh);
  RayHit out;
  fillHit(impl_->normals, rh.ray.tfar, rh.hit.geomID, rh.hit.primID, out);
  return out;
}

void RaycastScene::intersect(std::span<const Ray> rays, std::span<RayHit> hits,
                             bool coherent) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  if (coherent) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  const std::size_t n = std::min(rays.size(), hits.size());
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[kPacket];
  for (std::size_t base = 0; base < n; base += kPacket) {
    const int count = static_cast<int>(std::min<std::size_t>(kPacket, n - base));
    for (int i = 0; i < kPacket; ++i) {
      const Ray& r = rays[base + std::min(i, count - 1)];
      valid[i] = i < count ? -1 : 0;
      rh.ray.org_x[i] = r.origin.x();
      rh.ray.org_y[i] = r.origin.y();
      rh.ray.org_z[i] = r.origin.z();
      rh.ray.dir_x[i] = r.direction.x();
      rh.ray.dir_y[i] = r.direction.y();
      rh.ray.dir_z[i] = r.direction.z();
      rh.ray.tnear[i] = r.t_near;
      rh.ray.tfar[i] = r.t_far;
      rh.ray.time[i] = 0.f;
      rh.ray.mask[i] = 0xFFFFFFFFu;
      rh.ray.id[i] = static_cast<unsigned>(i);
      rh.ray.flags[i] = 0;
      rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, impl_->scene, &ctx, &rh);
    for (int i = 0; i < count; ++i) {
      fillHit(impl_->normals, rh.ray.tfar[i], rh.hit.geomID[i], rh.hit.primID[i], hits[base + i]);
    }
  }
}

bool RaycastScene::occluded(const Ray& ray) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRay r;
  r.org_x = ray.origin.x();
  r.org_y = ray.origin.y();
  r.org_z = ray.origin.z();
  r.dir_x = ray.direction.x();
  r.dir_y = ray.direction.y();
  r.dir_z = ray.direction.z();
  r.tnear = ray.t_near;
  r.tfar = ray.t_far;
  r.time = 0.f;
  r.mask = 0xFFFFFFFFu;
  r.id = 0;
  r.flags = 0;
  rtcOccluded1(impl_->scene, &ctx, &r);
  // Embree marks an occluded ray by setting tfar to -inf.
  return r.tfar < 0.f;
}

ClosestPoint RaycastScene::closestPoint(const Eigen::Vector3f& p, float max_distance) const {
  ClosestPoint best;
  PointQueryData data{&impl_->mesh, &best};
  RTCPointQuery q;
  q.x = p.x();
  q.y = p.y();
  q.z = p.z();
  q.time = 0.f;
  q.radius = max_distance;
  RTCPointQueryContext ctx;
  rtcInitPointQueryContext(&ctx);
  rtcPointQuery(impl_->scene, &q, &ctx, closestPointCallback, &data);
  return best;
}

const TriangleMesh& RaycastScene::mesh() const { return impl_->mesh; }

}  // namespace gs::sim
