#pragma once
// CPU offscreen rendering of a MuJoCo model through OSMesa (no display, no GPU): an OSMesa context
// owns the GL state, MuJoCo renders into its offscreen framebuffer, and the rows are flipped into a
// top-to-bottom RGB image. Shadows, reflections and the skybox are off (speed, and no stray colours
// under the colour mask). A renderer must be used on the thread that created it. Link OSMesa.
//
// Renderers on different threads (hudor-train --envs N) take turns: Debian 12's OSMesa (Mesa 22,
// llvmpipe) shares one screen among its contexts, and two threads rendering at once crashed it
// inside mjr_render (a segmentation fault in 3 of 62 runs of `hudor-train --envs 2` beside the
// kill test; both threads were in llvmpipe; docs/scaling.md). Every GL call of this file holds
// render_mutex(); MuJoCo's scene update and the rows' flip run outside it.

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "hudor/env/environment.hpp"
#include "hudor/sim/error.hpp"

namespace hudor::sim {

/// The lock every OffscreenRenderer holds while it calls GL: one OSMesa context at work at a time in
/// a process (see above).
inline std::mutex& render_mutex() {
  static std::mutex m;
  return m;
}

class OffscreenRenderer {
 public:
  /// Renders width x height images of `model` (the model's <visual><global offwidth/offheight>
  /// must be at least that large). Throws SimError if no GL context can be made.
  OffscreenRenderer(const mjModel* model, int width, int height) : model_(model), width_(width), height_(height) {
    if (width <= 0 || height <= 0) throw SimError("OffscreenRenderer: bad size " + std::to_string(width) + "x" + std::to_string(height));
    if (model->vis.global.offwidth < width || model->vis.global.offheight < height)
      throw SimError("OffscreenRenderer: the model's offscreen buffer is " + std::to_string(model->vis.global.offwidth) + "x" +
                     std::to_string(model->vis.global.offheight) + ", smaller than " + std::to_string(width) + "x" +
                     std::to_string(height) + " (set <visual><global offwidth offheight>)");
    const std::lock_guard lock(render_mutex());
    gl_context_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (gl_context_ == nullptr) throw SimError("OffscreenRenderer: OSMesaCreateContextExt failed");
    const int buffer_w = model->vis.global.offwidth;
    const int buffer_h = model->vis.global.offheight;
    gl_buffer_.resize(static_cast<std::size_t>(buffer_w) * buffer_h * 4);
    mjv_defaultScene(&scene_);
    mjv_defaultOption(&option_);
    mjv_defaultCamera(&camera_);
    mjr_defaultContext(&context_);
    try {
      make_current(buffer_w, buffer_h);
      mjv_makeScene(model, &scene_, 2000);
      mjr_makeContext(model, &context_, mjFONTSCALE_100);
      mjr_setBuffer(mjFB_OFFSCREEN, &context_);
      if (context_.currentBuffer != mjFB_OFFSCREEN) throw SimError("OffscreenRenderer: no offscreen framebuffer");
    } catch (...) {
      release_locked();
      throw;
    }
    scene_.flags[mjRND_SHADOW] = 0;
    scene_.flags[mjRND_REFLECTION] = 0;
    scene_.flags[mjRND_SKYBOX] = 0;
    rgb_flipped_.resize(static_cast<std::size_t>(width) * height * 3);
  }
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;
  ~OffscreenRenderer() { release(); }

  /// Renders the model's fixed camera `camera_id` in state `data` into image (resized if needed)
  /// and, if depth_m is given, its depth: width x height values, rows top to bottom, the distance
  /// along the optical axis (m), 0 where nothing was drawn.
  void render(mjData* data, int camera_id, env::RgbImage& image, std::vector<float>* depth_m = nullptr) {
    camera_.type = mjCAMERA_FIXED;
    camera_.fixedcamid = camera_id;
    mjv_updateScene(model_, data, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
    const mjrRect viewport{0, 0, width_, height_};
    if (depth_m != nullptr) depth_flipped_.resize(static_cast<std::size_t>(width_) * height_);
    {
      const std::lock_guard lock(render_mutex());
      make_current(model_->vis.global.offwidth, model_->vis.global.offheight);
      mjr_render(viewport, &scene_, &context_);
      mjr_readPixels(rgb_flipped_.data(), depth_m != nullptr ? depth_flipped_.data() : nullptr, viewport, &context_);
    }
    if (image.width != width_ || image.height != height_) image = env::RgbImage(width_, height_);
    const std::size_t row = static_cast<std::size_t>(width_) * 3;
    for (int y = 0; y < height_; ++y)  // OpenGL's rows run bottom to top
      std::memcpy(image.data.data() + static_cast<std::size_t>(y) * row,
                  rgb_flipped_.data() + static_cast<std::size_t>(height_ - 1 - y) * row, row);
    if (depth_m == nullptr) return;
    // The depth buffer's [0, 1] to metres: z = near / (1 - d (1 - near / far)), MuJoCo's clip planes.
    const float near = static_cast<float>(model_->vis.map.znear * model_->stat.extent);
    const float far = static_cast<float>(model_->vis.map.zfar * model_->stat.extent);
    depth_m->resize(depth_flipped_.size());
    for (int y = 0; y < height_; ++y)
      for (int x = 0; x < width_; ++x) {
        const float d = depth_flipped_[static_cast<std::size_t>(height_ - 1 - y) * width_ + x];
        (*depth_m)[static_cast<std::size_t>(y) * width_ + x] = d >= 1.0f ? 0.0f : near / (1.0f - d * (1.0f - near / far));
      }
  }

  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  /// Visualisation options (e.g. geom groups shown); shadows and reflections stay off.
  [[nodiscard]] mjvOption& option() { return option_; }

 private:
  // The GL objects are freed in their own context (another renderer may have been made current
  // since), then the context is unbound before it is destroyed: OSMesa keeps the framebuffer of
  // a context destroyed while current (LeakSanitizer saw it).
  void release() noexcept {
    const std::lock_guard lock(render_mutex());
    release_locked();
  }
  void release_locked() noexcept {
    const bool current = OSMesaMakeCurrent(gl_context_, gl_buffer_.data(), GL_UNSIGNED_BYTE, model_->vis.global.offwidth,
                                           model_->vis.global.offheight);
    if (current) mjr_freeContext(&context_);
    mjv_freeScene(&scene_);
    OSMesaMakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0);
    OSMesaDestroyContext(gl_context_);
  }

  void make_current(int buffer_w, int buffer_h) {
    if (!OSMesaMakeCurrent(gl_context_, gl_buffer_.data(), GL_UNSIGNED_BYTE, buffer_w, buffer_h))
      throw SimError("OffscreenRenderer: OSMesaMakeCurrent failed");
  }

  const mjModel* model_;
  int width_;
  int height_;
  OSMesaContext gl_context_ = nullptr;
  std::vector<unsigned char> gl_buffer_;
  std::vector<unsigned char> rgb_flipped_;
  std::vector<float> depth_flipped_;
  mjvScene scene_{};
  mjvOption option_{};
  mjvCamera camera_{};
  mjrContext context_{};
};

}  // namespace hudor::sim
