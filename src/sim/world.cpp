// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/sim/world.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "sim/rng.h"

namespace vo {
namespace sim {
using internal::Rng;

StereoCamera KittiLikeCamera() {
  StereoCamera c;
  c.fx = c.fy = 718.856;
  c.cx = 607.1928;
  c.cy = 185.2157;
  c.baseline = 0.5372;
  c.width = 1241;
  c.height = 376;
  return c;
}

StereoCamera DefaultTestCamera() {
  StereoCamera c;
  c.fx = c.fy = 500.0;
  c.cx = 319.5;
  c.cy = 239.5;
  c.baseline = 0.12;
  c.width = 640;
  c.height = 480;
  return c;
}

StereoCamera EurocLikeCamera() {
  StereoCamera c;
  c.fx = c.fy = 458.654;
  c.cx = 367.215;
  c.cy = 248.375;
  c.baseline = 0.110;
  c.width = 752;
  c.height = 480;
  return c;
}

StereoCamera NavcamLikeCamera() {
  StereoCamera c;
  // 45 deg horizontal field of view: fx = (640 / 2) / tan(22.5 deg).
  c.fx = c.fy = 320.0 / std::tan(22.5 * M_PI / 180.0);
  c.cx = 319.5;
  c.cy = 239.5;
  c.baseline = 0.20;
  c.width = 640;
  c.height = 480;
  return c;
}

// ---------------------------------------------------------------------------
// Texture

namespace {
inline float Smooth(float f) { return f * f * (3.f - 2.f * f); }

// Adds one octave of periodic value noise: a g x g lattice of uniform values in
// [-amp, amp], interpolated with smoothstep weights and wrapped at the border.
void AddValueNoise(cv::Mat* img, int g, float amp, Rng* rng) {
  const int n = img->rows;
  std::vector<float> lattice(static_cast<std::size_t>(g) * g);
  for (float& v : lattice) v = static_cast<float>(rng->Uniform(-amp, amp));
  const float scale = static_cast<float>(g) / n;
  std::vector<int> x0(n), x1(n);
  std::vector<float> wx(n);
  for (int x = 0; x < n; ++x) {
    const float gx = (x + 0.5f) * scale;
    const int i = static_cast<int>(std::floor(gx));
    x0[x] = ((i % g) + g) % g;
    x1[x] = (x0[x] + 1) % g;
    wx[x] = Smooth(gx - i);
  }
  for (int y = 0; y < n; ++y) {
    float* row = img->ptr<float>(y);
    const float* l0 = &lattice[static_cast<std::size_t>(x0[y]) * g];
    const float* l1 = &lattice[static_cast<std::size_t>(x1[y]) * g];
    const float wy = wx[y];
    for (int x = 0; x < n; ++x) {
      const float a = l0[x0[x]] + (l0[x1[x]] - l0[x0[x]]) * wx[x];
      const float b = l1[x0[x]] + (l1[x1[x]] - l1[x0[x]]) * wx[x];
      row[x] += a + (b - a) * wy;
    }
  }
}
}  // namespace

Texture Texture::Generate(int size, std::uint64_t seed) {
  VO_CHECK(size >= 16 && (size & (size - 1)) == 0);
  Rng rng(seed);
  cv::Mat img(size, size, CV_32F, cv::Scalar(0));
  // Amplitude ~ 1/f over octaves: power spectrum ~ 1/f^2 like natural images.
  // Coarse octaves first, then sharp shapes, then the fine octaves on top so
  // that the shapes are not flat inside.
  const int coarse_max = std::max(4, size / 32);
  for (int g = 4; g <= coarse_max; g *= 2) AddValueNoise(&img, g, 4.0f / g, &rng);
  const int shapes = std::max(20, size * size / 5000);
  for (int k = 0; k < shapes; ++k) {
    const double value = rng.Uniform(-0.5, 0.5);
    const int x = rng.UniformInt(size), y = rng.UniformInt(size);
    const int kind = rng.UniformInt(3);
    const int a = 3 + rng.UniformInt(size / 24 + 1), b = 3 + rng.UniformInt(size / 24 + 1);
    if (kind == 0) {
      cv::rectangle(img, cv::Rect(x, y, a, b), cv::Scalar(value), cv::FILLED, cv::LINE_8);
    } else if (kind == 1) {
      cv::circle(img, cv::Point(x, y), std::max(2, a / 2), cv::Scalar(value), cv::FILLED,
                 cv::LINE_8);
    } else {
      const int len = 4 * a;
      const double ang = rng.Uniform(0, 3.14159265);
      cv::line(img, cv::Point(x, y),
               cv::Point(x + static_cast<int>(len * std::cos(ang)),
                         y + static_cast<int>(len * std::sin(ang))),
               cv::Scalar(value), 1 + rng.UniformInt(3), cv::LINE_8);
    }
  }
  for (int g = coarse_max * 2; g <= size / 2; g *= 2) AddValueNoise(&img, g, 4.0f / g, &rng);
  cv::Scalar mean, stddev;
  cv::meanStdDev(img, mean, stddev);
  const double s = stddev[0] > 1e-9 ? 0.17 / stddev[0] : 1.0;  // little clipping at 0.02 / 0.98
  img.convertTo(img, CV_32F, s, 0.5 - s * mean[0]);
  cv::min(img, 0.98, img);
  cv::max(img, 0.02, img);
  Texture t;
  t.size_ = size;
  t.mips_.push_back(img);
  while (t.mips_.back().rows > 4) {
    cv::Mat half;
    cv::resize(t.mips_.back(), half, cv::Size(t.mips_.back().cols / 2, t.mips_.back().rows / 2),
               0, 0, cv::INTER_AREA);
    t.mips_.push_back(half);
  }
  return t;
}

float Texture::SampleLevel(int l, double x, double y) const {
  const cv::Mat& m = mips_[l];
  const int mask = m.rows - 1;
  const double scale = 1.0 / static_cast<double>(1 << l);
  const double xl = (x + 0.5) * scale - 0.5, yl = (y + 0.5) * scale - 0.5;
  const double fx0 = std::floor(xl), fy0 = std::floor(yl);
  const float ax = static_cast<float>(xl - fx0), ay = static_cast<float>(yl - fy0);
  // Wrap with a mask: sizes are powers of two; the int64 cast keeps large
  // coordinates exact.
  const int ix = static_cast<int>(static_cast<long long>(fx0) & mask);
  const int iy = static_cast<int>(static_cast<long long>(fy0) & mask);
  const int ix1 = (ix + 1) & mask, iy1 = (iy + 1) & mask;
  const float* data = reinterpret_cast<const float*>(m.data);
  const std::size_t stride = static_cast<std::size_t>(m.cols);
  const float* r0 = data + iy * stride;
  const float* r1 = data + iy1 * stride;
  const float a = r0[ix] + (r0[ix1] - r0[ix]) * ax;
  const float b = r1[ix] + (r1[ix1] - r1[ix]) * ax;
  return a + (b - a) * ay;
}

namespace {
// log2 for mip selection: exponent plus a quadratic fit of log2 on the
// mantissa in [1, 2) (error < 0.01 levels, far below what blending can show).
inline float FastLog2(float x) {
  int e;
  const float m = std::frexp(x, &e) * 2.0f;  // [1, 2)
  return static_cast<float>(e - 2) + (-0.34484843f * m + 2.02466578f) * m - 0.67487759f;
}
}  // namespace

float Texture::Sample(double x, double y, double footprint) const {
  if (!(footprint > 1.0)) return SampleLevel(0, x, y);
  const float lambda = FastLog2(static_cast<float>(footprint));
  const int last = levels() - 1;
  if (lambda >= last) return SampleLevel(last, x, y);
  const int l0 = std::max(0, static_cast<int>(lambda));
  const float f = std::clamp(lambda - l0, 0.0f, 1.0f);
  const float a = SampleLevel(l0, x, y);
  if (f < 1.0f / 64) return a;
  const float b = SampleLevel(l0 + 1, x, y);
  return a + (b - a) * f;
}

// ---------------------------------------------------------------------------
// World

World::World(std::uint64_t seed, int num_textures, int texture_size) : seed_(seed) {
  auto tex = std::make_shared<std::vector<Texture>>();
  for (int i = 0; i < num_textures; ++i) {
    tex->push_back(Texture::Generate(texture_size, seed * 1000003ULL + static_cast<std::uint64_t>(i)));
  }
  textures_ = tex;
}

int World::AddQuad(const Quad& quad) {
  Quad q = quad;
  q.axis_u.normalize();
  q.axis_v = (q.axis_v - q.axis_v.dot(q.axis_u) * q.axis_u).normalized();
  q.texture = std::max(0, std::min(num_textures() - 1, q.texture));
  quads_.push_back(q);
  return static_cast<int>(quads_.size()) - 1;
}

void World::AddBox(double cx, double cz, double floor_y, double w, double h, double d,
                   double yaw, int texture, double tpm) {
  // Box frame: x' = (cos, 0, -sin) ... rotation about y by yaw.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d c(cx, floor_y, cz);
  const Eigen::Vector3d ex = R.col(0), ez = R.col(2), up(0, -1, 0);
  auto corner = [&](double sx, double sz) { return c + sx * 0.5 * w * ex + sz * 0.5 * d * ez; };
  struct Side {
    Eigen::Vector3d o, u;
    double len;
  };
  const Side sides[4] = {{corner(-1, -1), ex, w}, {corner(1, -1), ez, d},
                         {corner(1, 1), -ex, w}, {corner(-1, 1), -ez, d}};
  int k = 0;
  for (const Side& s : sides) {
    Quad q;
    q.origin = s.o;
    q.axis_u = s.u;
    q.axis_v = up;
    q.width = s.len;
    q.height = h;
    q.texture = texture;
    q.texels_per_m = tpm;
    q.texture_offset = Eigen::Vector2d(137.0 * k + 31.0 * cx, 71.0 * k + 17.0 * cz);
    q.albedo = 0.85 + 0.05 * k;
    AddQuad(q);
    ++k;
  }
  Quad top;
  top.origin = corner(-1, -1) + h * up;
  top.axis_u = ex;
  top.axis_v = ez;
  top.width = w;
  top.height = d;
  top.texture = texture;
  top.texels_per_m = tpm;
  top.albedo = 1.1;
  AddQuad(top);
}

bool World::Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double* t_hit,
                      int* quad, Eigen::Vector2d* st) const {
  double best = std::numeric_limits<double>::infinity();
  int best_q = -1;
  Eigen::Vector2d best_st(0, 0);
  for (std::size_t i = 0; i < quads_.size(); ++i) {
    const Quad& q = quads_[i];
    const Eigen::Vector3d n = q.axis_u.cross(q.axis_v);
    const double denom = n.dot(dir);
    if (std::abs(denom) < 1e-12) continue;
    const double t = n.dot(q.origin - origin) / denom;
    if (!(t > 1e-9) || t >= best) continue;
    const Eigen::Vector3d p = origin + t * dir - q.origin;
    const double s = p.dot(q.axis_u), r = p.dot(q.axis_v);
    if (s < 0 || s > q.width || r < 0 || r > q.height) continue;
    best = t;
    best_q = static_cast<int>(i);
    best_st = Eigen::Vector2d(s, r);
  }
  if (best_q < 0) return false;
  if (t_hit) *t_hit = best;
  if (quad) *quad = best_q;
  if (st) *st = best_st;
  return true;
}

float World::Shade(int qi, double s, double t, double metres_per_pixel) const {
  const Quad& q = quads_[qi];
  const Texture& tex = (*textures_)[q.texture];
  return static_cast<float>(q.albedo) *
         tex.Sample(s * q.texels_per_m + q.texture_offset.x(),
                    t * q.texels_per_m + q.texture_offset.y(), metres_per_pixel * q.texels_per_m);
}

// ---------------------------------------------------------------------------
// Rendering

namespace {

struct ViewQuad {
  int index;
  Eigen::Vector3d o, u, v, n;  // camera frame
  double c;                    // n . p = c on the plane
  int x0, x1, y0, y1;          // pixel bounding box (inclusive)
  int nv;                      // projected (clipped) polygon, convex
  double pu[8], pv[8];
};

// A table of standard normal samples: pixel noise needs speed, not tails
// beyond ~4.5 sigma; indexing it with 16 random bits is ~10x faster than
// Box-Muller per pixel and just as deterministic.
const std::vector<float>& GaussianTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(1 << 16);
    internal::Rng rng(0x5eed);
    for (float& v : t) v = static_cast<float>(rng.Gaussian());
    return t;
  }();
  return table;
}

constexpr double kNear = 0.02;

}  // namespace

double FrameGain(const RenderOptions& options, std::uint64_t frame_seed) {
  if (!(options.gain_jitter > 0)) return options.gain;
  // Own stream (salted), so the draw does not shift the pixel noise sequence.
  Rng rng(frame_seed ^ 0x6a09e667f3bcc909ULL);
  return options.gain * rng.Uniform(1.0 - options.gain_jitter, 1.0 + options.gain_jitter);
}

namespace {
// The camera's nuisances after the gain, on a CV_32F image in grey levels:
// Gaussian blur (blur_sigma), then white Gaussian noise (noise_sigma) from
// `noise_seed`'s stream.
void BlurAndAddNoise(const RenderOptions& options, std::uint64_t noise_seed, cv::Mat* img) {
  if (options.blur_sigma > 0) {
    cv::GaussianBlur(*img, *img, cv::Size(0, 0), options.blur_sigma, options.blur_sigma,
                     cv::BORDER_REFLECT);
  }
  if (options.noise_sigma > 0) {
    // Hashed: the seeds of consecutive frames and of a pair's two images are
    // consecutive integers, and unhashed their noise fields were copies of
    // one stream shifted by 4 px per seed step (right = left moved 4 px, the
    // next left = this left moved 8 px: a false disparity and a false flow
    // that trackers locked onto in flat blurred areas).
    Rng rng(internal::HashSeed(noise_seed));
    const std::vector<float>& table = GaussianTable();
    const float sigma = static_cast<float>(options.noise_sigma);
    for (int r = 0; r < img->rows; ++r) {
      float* p = img->ptr<float>(r);
      for (int c = 0; c < img->cols; c += 4) {
        std::uint64_t bits = rng.Next();  // four 16-bit table indices
        for (int k = c; k < std::min(c + 4, img->cols); ++k, bits >>= 16) {
          p[k] += sigma * table[bits & 0xffff];
        }
      }
    }
  }
}
}  // namespace

Status DegradeStereo(const RenderOptions& options, std::uint64_t noise_seed, StereoFrame* frame) {
  VO_RETURN_IF_ERROR(options.Validate().WithContext("RenderOptions"));
  const double gain = FrameGain(options, noise_seed);
  cv::Mat* views[2] = {&frame->left, &frame->right};
  for (int k = 0; k < 2; ++k) {
    cv::Mat& v = *views[k];
    if (v.empty() || v.type() != CV_8UC1) {
      return InvalidArgumentError(std::string("DegradeStereo: the ") + (k ? "right" : "left") +
                                  " image must be a non-empty CV_8UC1 image");
    }
    cv::Mat f;
    v.convertTo(f, CV_32F, gain, options.exposure);
    BlurAndAddNoise(options, 2 * noise_seed + static_cast<std::uint64_t>(k), &f);
    cv::Mat out;  // a new buffer: the source may share v's pixels
    f.convertTo(out, CV_8U);  // rounds and saturates
    v = out;
  }
  return OkStatus();
}

Status RenderView(const World& world, const StereoCamera& cam_in,
                  const Eigen::Isometry3d& T_world_view, const RenderOptions& options,
                  std::uint64_t noise_seed, cv::Mat* image, cv::Mat* depth) {
  VO_RETURN_IF_ERROR(options.Validate().WithContext("RenderOptions"));
  if (!(cam_in.fx > 0) || !(cam_in.fy > 0) || cam_in.width <= 0 || cam_in.height <= 0) {
    return InvalidArgumentError("RenderView: camera needs fx, fy > 0 and a positive size");
  }
  if (!T_world_view.matrix().allFinite()) {
    return InvalidArgumentError("RenderView: pose is not finite");
  }
  const int ss = options.supersample;
  const int W = cam_in.width * ss, H = cam_in.height * ss;
  // Pixel centres: high-res pixel k is at low-res coordinate (k + 0.5) / ss - 0.5.
  const double fx = cam_in.fx * ss, fy = cam_in.fy * ss;
  const double cx = (cam_in.cx + 0.5) * ss - 0.5, cy = (cam_in.cy + 0.5) * ss - 0.5;
  const Eigen::Isometry3d T_view_world = T_world_view.inverse();
  const Eigen::Matrix3d R = T_view_world.linear();
  const Eigen::Vector3d tr = T_view_world.translation();

  // 1. Set up every rectangle that can be visible: near-plane clipping of its
  //    polygon, projection, bounding box.
  std::vector<ViewQuad> vq;
  const auto& quads = world.quads();
  vq.reserve(quads.size());
  for (std::size_t i = 0; i < quads.size(); ++i) {
    const Quad& q = quads[i];
    ViewQuad v;
    v.index = static_cast<int>(i);
    v.o = R * q.origin + tr;
    v.u = R * q.axis_u;
    v.v = R * q.axis_v;
    v.n = v.u.cross(v.v);
    v.c = v.n.dot(v.o);
    if (std::abs(v.c) < 1e-9) continue;  // plane through the optical centre: edge-on
    // Nearest point of the rectangle to the camera centre (distance culling).
    const double s0 = std::clamp(-v.o.dot(v.u), 0.0, q.width);
    const double t0 = std::clamp(-v.o.dot(v.v), 0.0, q.height);
    if ((v.o + s0 * v.u + t0 * v.v).norm() > options.max_distance_m) continue;
    Eigen::Vector3d poly[4] = {v.o, v.o + q.width * v.u, v.o + q.width * v.u + q.height * v.v,
                               v.o + q.height * v.v};
    // Sutherland-Hodgman against z >= kNear.
    Eigen::Vector3d clipped[8];
    int nc = 0;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d& a = poly[k];
      const Eigen::Vector3d& b = poly[(k + 1) % 4];
      const bool ia = a.z() >= kNear, ib = b.z() >= kNear;
      if (ia) clipped[nc++] = a;
      if (ia != ib) {
        const double f = (kNear - a.z()) / (b.z() - a.z());
        clipped[nc++] = a + f * (b - a);
      }
    }
    if (nc < 3) continue;
    double umin = 1e30, umax = -1e30, vmin = 1e30, vmax = -1e30;
    v.nv = nc;
    for (int k = 0; k < nc; ++k) {
      const double pu = fx * clipped[k].x() / clipped[k].z() + cx;
      const double pv = fy * clipped[k].y() / clipped[k].z() + cy;
      v.pu[k] = pu;
      v.pv[k] = pv;
      umin = std::min(umin, pu);
      umax = std::max(umax, pu);
      vmin = std::min(vmin, pv);
      vmax = std::max(vmax, pv);
    }
    if (umax < -1 || vmax < -1 || umin > W || vmin > H) continue;
    v.x0 = std::max(0, static_cast<int>(std::floor(umin)));
    v.x1 = std::min(W - 1, static_cast<int>(std::ceil(umax)));
    v.y0 = std::max(0, static_cast<int>(std::floor(vmin)));
    v.y1 = std::min(H - 1, static_cast<int>(std::ceil(vmax)));
    if (v.x0 > v.x1 || v.y0 > v.y1) continue;
    vq.push_back(v);
  }

  // 2. Visibility: per pixel, nearest ray-plane hit inside the rectangle.
  // Per-thread scratch buffers: re-allocating ~8 MB per view costs more in
  // page faults than the ray casting itself.
  thread_local cv::Mat zbuf, qbuf, sbuf, tbuf, radiance;
  zbuf.create(H, W, CV_32F);
  zbuf.setTo(cv::Scalar(std::numeric_limits<float>::infinity()));
  qbuf.create(H, W, CV_32S);
  qbuf.setTo(cv::Scalar(-1));
  sbuf.create(H, W, CV_32F);
  tbuf.create(H, W, CV_32F);
  radiance.create(H, W, CV_32F);
  const double ifx = 1.0 / fx, ify = 1.0 / fy;
  for (std::size_t k = 0; k < vq.size(); ++k) {
    const ViewQuad& v = vq[k];
    const Quad& q = quads[v.index];
    const double uo = v.u.dot(v.o), vo = v.v.dot(v.o);
    for (int r = v.y0; r <= v.y1; ++r) {
      // Column span of the convex polygon on this row (+-1 px margin; the
      // exact inside test below decides).
      double smin = 1e30, smax = -1e30;
      for (int k = 0; k < v.nv; ++k) {
        const int k1 = (k + 1) % v.nv;
        const double va = v.pv[k], vb = v.pv[k1];
        if ((va - r) * (vb - r) > 0) continue;
        if (va == vb) {
          smin = std::min({smin, v.pu[k], v.pu[k1]});
          smax = std::max({smax, v.pu[k], v.pu[k1]});
          continue;
        }
        const double uu = v.pu[k] + (r - va) * (v.pu[k1] - v.pu[k]) / (vb - va);
        smin = std::min(smin, uu);
        smax = std::max(smax, uu);
      }
      // Rows just outside the vertex range still get the bounding box.
      const int c0 = smin <= smax ? std::max(v.x0, static_cast<int>(std::floor(smin)) - 1) : v.x0;
      const int c1 = smin <= smax ? std::min(v.x1, static_cast<int>(std::ceil(smax)) + 1) : v.x1;
      const double dy = (r - cy) * ify;
      // n.d, u.d, v.d are affine in the column: a + b * col.
      const double n_a = v.n.y() * dy + v.n.z() - v.n.x() * cx * ifx, n_b = v.n.x() * ifx;
      const double u_a = v.u.y() * dy + v.u.z() - v.u.x() * cx * ifx, u_b = v.u.x() * ifx;
      const double w_a = v.v.y() * dy + v.v.z() - v.v.x() * cx * ifx, w_b = v.v.x() * ifx;
      float* zr = zbuf.ptr<float>(r);
      int* qr = qbuf.ptr<int>(r);
      float* sr = sbuf.ptr<float>(r);
      float* tr2 = tbuf.ptr<float>(r);
      for (int col = c0; col <= c1; ++col) {
        const double nd = n_a + n_b * col;
        const double Z = v.c / nd;
        if (!(Z > kNear) || Z >= zr[col]) continue;
        const double s = Z * (u_a + u_b * col) - uo;
        if (s < 0 || s > q.width) continue;
        const double t = Z * (w_a + w_b * col) - vo;
        if (t < 0 || t > q.height) continue;
        zr[col] = static_cast<float>(Z);
        qr[col] = static_cast<int>(k);
        sr[col] = static_cast<float>(s);
        tr2[col] = static_cast<float>(t);
      }
    }
  }

  // 3. Shading (once per pixel) with the mip level from the footprint.
  const float sky = world.sky();
  for (int r = 0; r < H; ++r) {
    const double dy = (r - cy) * ify;
    const float* zr = zbuf.ptr<float>(r);
    const int* qr = qbuf.ptr<int>(r);
    const float* sr = sbuf.ptr<float>(r);
    const float* tr2 = tbuf.ptr<float>(r);
    float* out = radiance.ptr<float>(r);
    for (int col = 0; col < W; ++col) {
      if (qr[col] < 0) {
        out[col] = sky;
        continue;
      }
      const ViewQuad& v = vq[qr[col]];
      const double dx = (col - cx) * ifx;
      const double dn = std::sqrt(dx * dx + dy * dy + 1.0);
      const double cos_inc = std::max(0.05, std::abs(v.n.x() * dx + v.n.y() * dy + v.n.z()) / dn);
      // Footprint: range / f across the ray, range / (f cos) along the slant;
      // their geometric mean trades blur against aliasing on oblique planes.
      const double mpp = zr[col] * dn * ifx / std::sqrt(cos_inc);
      out[col] = world.Shade(v.index, sr[col], tr2[col], mpp);
    }
  }
  cv::Mat img;
  radiance.convertTo(img, CV_32F, 255.0 * FrameGain(options, noise_seed), options.exposure);
  if (ss > 1) {
    cv::resize(img, img, cv::Size(cam_in.width, cam_in.height), 0, 0, cv::INTER_AREA);
  }
  BlurAndAddNoise(options, noise_seed, &img);
  img.convertTo(*image, CV_8U);  // rounds and saturates
  if (depth) {
    cv::Mat d = zbuf.clone();
    d.setTo(0, qbuf < 0);
    if (ss > 1) cv::resize(d, d, cv::Size(cam_in.width, cam_in.height), 0, 0, cv::INTER_NEAREST);
    *depth = d;
  }
  return OkStatus();
}

Status RenderStereo(const World& world, const StereoCamera& camera,
                    const Eigen::Isometry3d& T_world_cam, const RenderOptions& options,
                    std::uint64_t noise_seed, StereoFrame* frame, cv::Mat* left_depth) {
  VO_RETURN_IF_ERROR(camera.Validate());
  Eigen::Isometry3d T_cam_right = Eigen::Isometry3d::Identity();
  T_cam_right.translation() = Eigen::Vector3d(camera.baseline, 0, 0);
  VO_RETURN_IF_ERROR(options.Validate().WithContext("RenderOptions"));
  // One gain for the pair (a stereo head shares its exposure control).
  RenderOptions pair = options;
  pair.gain = FrameGain(options, noise_seed);
  pair.gain_jitter = 0.0;
  VO_RETURN_IF_ERROR(
      RenderView(world, camera, T_world_cam, pair, 2 * noise_seed, &frame->left, left_depth));
  VO_RETURN_IF_ERROR(RenderView(world, camera, T_world_cam * T_cam_right, pair,
                                2 * noise_seed + 1, &frame->right));
  return OkStatus();
}

}  // namespace sim
}  // namespace vo
