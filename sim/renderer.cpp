#include "sim/renderer.hpp"

#include <atomic>

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <stdexcept>

#include "sim/mujoco_error.hpp"

namespace posetriage::sim {

struct Renderer::Impl {
  OSMesaContext context = nullptr;
  std::vector<unsigned char> window;  // OSMesa's default framebuffer (MuJoCo renders off-screen)
  int width = 0;
  int height = 0;
  mjvScene scene;
  mjvOption option;
  mjrContext render_context;
  std::vector<unsigned char> rgb;
  std::vector<float> zbuffer;

  ~Impl() {
    if (context != nullptr) {
      // GL objects belong to this context: it must be current when they are freed.
      OSMesaMakeCurrent(context, window.data(), GL_UNSIGNED_BYTE, width, height);
      mjr_freeContext(&render_context);
      mjv_freeScene(&scene);
      OSMesaDestroyContext(context);
    }
  }

  void make_current(int width, int height) {
    if (!OSMesaMakeCurrent(context, window.data(), GL_UNSIGNED_BYTE, width, height)) {
      throw MujocoError("OSMesa: cannot make the off-screen context current");
    }
  }
};

namespace {
std::atomic<bool> gl_started{false};
}  // namespace

bool gl_started_in_this_process() { return gl_started.load(); }

Renderer::Renderer(const mjModel* model, int width, int height)
    : impl_(std::make_unique<Impl>()), width_(width), height_(height) {
  gl_started = true;
  install_mujoco_hooks();
  MujocoScope scope("creating the off-screen renderer");
  if (model->vis.global.offwidth < width || model->vis.global.offheight < height) {
    throw MujocoError("the model's off-screen buffer (" +
                      std::to_string(model->vis.global.offwidth) + " x " +
                      std::to_string(model->vis.global.offheight) + ") is smaller than " +
                      std::to_string(width) + " x " + std::to_string(height));
  }
  impl_->context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (impl_->context == nullptr) throw MujocoError("OSMesa: cannot create a context");
  impl_->window.resize(static_cast<std::size_t>(width) * height * 4);
  impl_->width = width;
  impl_->height = height;
  impl_->make_current(width, height);
  mjv_defaultScene(&impl_->scene);
  mjv_defaultOption(&impl_->option);
  mjr_defaultContext(&impl_->render_context);
  mjv_makeScene(model, &impl_->scene, 2000);
  mjr_makeContext(model, &impl_->render_context, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &impl_->render_context);
  if (impl_->render_context.currentBuffer != mjFB_OFFSCREEN) {
    throw MujocoError("the off-screen framebuffer is not supported by this OpenGL");
  }
  impl_->rgb.resize(static_cast<std::size_t>(width) * height * 3);
  impl_->zbuffer.resize(static_cast<std::size_t>(width) * height);
}

Renderer::~Renderer() = default;

void Renderer::set_group_visible(int group, bool visible) {
  impl_->option.geomgroup[group] = visible ? 1 : 0;
}

RenderedView Renderer::render(const mjModel* model, mjData* data, int camera_id, bool with_rgb,
                              bool with_segmentation) {
  MujocoScope scope("rendering camera " + std::to_string(camera_id));
  Impl& r = *impl_;
  r.make_current(width_, height_);
  mjr_setBuffer(mjFB_OFFSCREEN, &r.render_context);
  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FIXED;
  camera.fixedcamid = camera_id;
  const mjrRect viewport = {0, 0, width_, height_};
  const std::size_t pixels = static_cast<std::size_t>(width_) * height_;

  RenderedView view;
  view.camera = camera_intrinsics(model, camera_id, width_, height_);
  view.T_world_cam = camera_pose(model, data, camera_id);

  // Colour and depth pass; OpenGL's rows start at the bottom, so every image is flipped.
  mjv_updateScene(model, data, &r.option, nullptr, &camera, mjCAT_ALL, &r.scene);
  mjr_render(viewport, &r.scene, &r.render_context);
  mjr_readPixels(with_rgb ? r.rgb.data() : nullptr, r.zbuffer.data(), viewport, &r.render_context);
  const double extent = model->stat.extent;
  const double znear = model->vis.map.znear * extent;
  const double zfar = model->vis.map.zfar * extent;
  view.depth.width = width_;
  view.depth.height = height_;
  view.depth.depth.resize(pixels);
  for (int v = 0; v < height_; ++v) {
    const std::size_t src = static_cast<std::size_t>(height_ - 1 - v) * width_;
    const std::size_t dst = static_cast<std::size_t>(v) * width_;
    for (int u = 0; u < width_; ++u)
      view.depth.depth[dst + u] = linear_depth(r.zbuffer[src + u], znear, zfar);
  }
  if (with_rgb) {
    view.rgb.resize(pixels * 3);
    for (int v = 0; v < height_; ++v) {
      std::copy_n(&r.rgb[static_cast<std::size_t>(height_ - 1 - v) * width_ * 3], width_ * 3,
                  &view.rgb[static_cast<std::size_t>(v) * width_ * 3]);
    }
  }

  // Segmentation pass: every geom drawn in the colour of its scene index + 1.
  if (with_segmentation) {
    r.scene.flags[mjRND_SEGMENT] = 1;
    r.scene.flags[mjRND_IDCOLOR] = 1;
    mjr_render(viewport, &r.scene, &r.render_context);
    mjr_readPixels(r.rgb.data(), nullptr, viewport, &r.render_context);
    r.scene.flags[mjRND_SEGMENT] = 0;
    r.scene.flags[mjRND_IDCOLOR] = 0;
    view.geom.assign(pixels, -1);
    for (int v = 0; v < height_; ++v) {
      for (int u = 0; u < width_; ++u) {
        const unsigned char* c =
            &r.rgb[(static_cast<std::size_t>(height_ - 1 - v) * width_ + u) * 3];
        const int index = c[0] + 256 * c[1] + 65536 * c[2] - 1;
        if (index < 0 || index >= r.scene.ngeom) continue;
        const mjvGeom& g = r.scene.geoms[index];
        if (g.objtype == mjOBJ_GEOM) view.geom[static_cast<std::size_t>(v) * width_ + u] = g.objid;
      }
    }
  }
  return view;
}

core::geometry::PinholeCamera camera_intrinsics(const mjModel* model, int camera_id, int width,
                                                int height) {
  core::geometry::PinholeCamera camera;
  camera.width = width;
  camera.height = height;
  const double fovy = model->cam_fovy[camera_id] * M_PI / 180.0;
  camera.fy = 0.5 * height / std::tan(0.5 * fovy);
  camera.fx = camera.fy;
  camera.cx = 0.5 * width - 0.5;
  camera.cy = 0.5 * height - 0.5;
  return camera;
}

Eigen::Isometry3d camera_pose(const mjModel*, const mjData* data, int camera_id) {
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R_world_mj(data->cam_xmat +
                                                                                  9 * camera_id);
  // MuJoCo camera (x right, y up, looking along -z) -> OpenCV camera: flip y and z.
  T_world_cam.linear() = R_world_mj * Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
  T_world_cam.translation() = Eigen::Map<const Eigen::Vector3d>(data->cam_xpos + 3 * camera_id);
  return T_world_cam;
}

float linear_depth(float zbuffer, double znear, double zfar) {
  if (zbuffer >= 1.0f) return 0.0f;
  // Inverse of the perspective depth mapping d = (1/znear - 1/z) / (1/znear - 1/zfar).
  return static_cast<float>(znear / (1.0 - zbuffer * (1.0 - znear / zfar)));
}

}  // namespace posetriage::sim
