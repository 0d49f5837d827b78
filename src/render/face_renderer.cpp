#include "jawsim/render/face_renderer.hpp"

#include "jawsim/face/lip_field.hpp"
#include "jawsim/lattice/blend_frames.hpp"
#include "jawsim/render/png_io.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace jawsim::render {

Eigen::Vector3f eye_colour(const std::string& object_name, const FaceColours& colours) {
  switch (eye_part_of(object_name)) {
    case EyePart::kPupil: return colours.pupil;
    case EyePart::kIris: return colours.iris;
    case EyePart::kCaruncle: return colours.caruncle;
    case EyePart::kSclera: break;
  }
  return colours.sclera;
}

FaceSkinGeometry skin_geometry(const FaceSkin& skin) {
  FaceSkinGeometry g;
  g.rest_x_W = skin.initial.x_W;
  g.triangles = skin.triangles;
  g.inner_W = skin.inner_W;
  g.mandible_weight = skin.mandible_weight;
  g.inner_on_arc = skin.blend_path == BlendPath::kArc;
  return g;
}

// A simple tongue in the mandible's rest frame (m): an ellipsoid on the floor of the
// mouth inside the lower arch, centre (0, -0.050, 0.043), semi-axes 18 x 8 x 27 mm, so
// its tip stays behind the lower incisors (lingual faces at z of about 0.075), its back
// between the molars and its top 6 mm under the occlusal plane (y = -0.036); its lower
// half is hidden in the mandible's body. 288 triangles, wound outward.
TriangleMesh tongue_mesh() {
  constexpr int kLat = 8, kLon = 18;
  const Vec3 c(0.0, -0.050, 0.043), semi(0.018, 0.008, 0.027);
  TriangleMesh m;
  m.name = "tongue";
  m.vertices.push_back(c + Vec3(0.0, semi.y(), 0.0));  // top
  for (int i = 1; i < kLat; ++i) {
    const double polar = M_PI * i / kLat;
    for (int j = 0; j < kLon; ++j) {
      const double az = 2.0 * M_PI * j / kLon;
      m.vertices.push_back(c + Vec3(semi.x() * std::sin(polar) * std::sin(az),
                                    semi.y() * std::cos(polar),
                                    semi.z() * std::sin(polar) * std::cos(az)));
    }
  }
  m.vertices.push_back(c - Vec3(0.0, semi.y(), 0.0));  // bottom
  const int bottom = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [](int i, int j) { return 1 + (i - 1) * kLon + (j % kLon); };
  // Counter-clockwise seen from outside (positive signed volume, checked when written).
  for (int j = 0; j < kLon; ++j) m.triangles.push_back({0, ring(1, j), ring(1, j + 1)});
  for (int i = 1; i < kLat - 1; ++i) {
    for (int j = 0; j < kLon; ++j) {
      m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)});
      m.triangles.push_back({ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)});
    }
  }
  for (int j = 0; j < kLon; ++j)
    m.triangles.push_back({bottom, ring(kLat - 1, j + 1), ring(kLat - 1, j)});
  return m;
}

struct FaceRenderer::Impl {
  FaceBones bones;
  FaceSkinGeometry skin;
  FaceRenderOptions opt;
  std::unique_ptr<OffscreenRenderer> backend;
  Camera camera;
  Eigen::AlignedBox3d rest_box_W;
  std::vector<float> lip;
  std::vector<float> lip_q;  // lip_field per skin node
  std::vector<Vec3> inner_now_W;
  std::vector<DrawMesh> draw_list;
  std::vector<TriangleMesh> tongue{tongue_mesh()};

  void check_sizes() const;
  void colour_skin();
  void add_bones(const std::vector<TriangleMesh>& meshes, const Eigen::Vector3f& rgb,
                 const Iso3& X_WM);
  void add_eyes();
  void add_inner_layer(const Iso3& X_WM);
  void add_skin(const Eigen::VectorXd& x_W);
};

void FaceRenderer::Impl::check_sizes() const {
  const auto n = static_cast<std::size_t>(skin.rest_x_W.size() / 3);
  if (skin.rest_x_W.size() % 3 != 0 || n == 0) {
    throw std::invalid_argument("FaceRenderer: rest_x_W must hold 3 coordinates per node");
  }
  if (!skin.inner_W.empty() && (skin.inner_W.size() != n || skin.mandible_weight.size() != n)) {
    throw std::invalid_argument(
        "FaceRenderer: inner_W and mandible_weight need one entry "
        "per skin node");
  }
  if (opt.width <= 0 || opt.height <= 0) {
    throw std::invalid_argument("FaceRenderer: image size must be positive");
  }
}

// The lip field per node (lip_field), which the skin's fragments turn into the lip
// colour's share, and the lip weight per node that follows from it.
void FaceRenderer::Impl::colour_skin() {
  const auto n = static_cast<std::size_t>(skin.rest_x_W.size() / 3);
  lip_q =
      opt.colour_lips ? lip_field(skin.rest_x_W, skin.triangles) : std::vector<float>(n, kNoLip);
  lip.resize(n);
  for (std::size_t i = 0; i < n; ++i) lip[i] = lip_weight_of(lip_q[i]);
}

void FaceRenderer::Impl::add_bones(const std::vector<TriangleMesh>& meshes,
                                   const Eigen::Vector3f& rgb, const Iso3& X_WM) {
  for (const TriangleMesh& m : meshes) {
    DrawMesh d = mesh_view(m.vertices, m.triangles);
    d.colour << rgb, 1.0f;
    d.X_WM = X_WM;
    draw_list.push_back(d);
  }
}

void FaceRenderer::Impl::add_eyes() {
  for (const TriangleMesh& m : bones.eyes) {
    DrawMesh d = mesh_view(m.vertices, m.triangles);
    const Eigen::Vector3f rgb = eye_colour(m.name, opt.colours);
    d.colour = Eigen::Vector4f(rgb.x(), rgb.y(), rgb.z(), 1.0f);
    d.glossy = true;
    draw_list.push_back(d);
  }
}

// Inner points follow the skull and the mandible with the skin's blend weights w (the
// skull does not move): on the arc p_W = X_SB(w) p_W(0), X_SB(w) the blend frame that
// has turned the fraction w of the way about the hinge, or on the chord
// p_W = (1 - w) p_W(0) + w X_WM p_W(0).
void FaceRenderer::Impl::add_inner_layer(const Iso3& X_WM) {
  if (!opt.show_inner_layer || skin.inner_W.empty() || opt.skin_style == MeshStyle::kOpaque) {
    return;
  }
  inner_now_W.resize(skin.inner_W.size());
  for (std::size_t i = 0; i < skin.inner_W.size(); ++i) {
    const double w = skin.mandible_weight[i];
    inner_now_W[i] = skin.inner_on_arc
                         ? Vec3(blend_pose(X_WM, w, skin.blend_pivot_S) * skin.inner_W[i])
                         : Vec3((1.0 - w) * skin.inner_W[i] + w * (X_WM * skin.inner_W[i]));
  }
  DrawMesh d = mesh_view(inner_now_W, skin.triangles);
  d.colour << opt.colours.inner, 1.0f;
  d.style = MeshStyle::kWireframe;
  draw_list.push_back(d);
}

void FaceRenderer::Impl::add_skin(const Eigen::VectorXd& x_W) {
  DrawMesh d = mesh_view(x_W, skin.triangles);
  d.colour << opt.colours.skin, opt.skin_alpha;
  d.vertex_mix_field = lip_q.data();
  d.mix_colour = opt.colours.lips;
  d.mix_edges = Eigen::Vector2f(static_cast<float>(kLipEdges[0]), static_cast<float>(kLipEdges[1]));
  d.style = opt.skin_style;
  d.skin = opt.skin_style == MeshStyle::kOpaque;
  draw_list.push_back(d);
}

FaceRenderer::FaceRenderer(FaceBones bones, FaceSkinGeometry skin, const FaceRenderOptions& options,
                           std::unique_ptr<OffscreenRenderer> backend)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.bones = std::move(bones);
  d.skin = std::move(skin);
  d.opt = options;
  d.check_sizes();
  d.colour_skin();
  for (Eigen::Index i = 0; i < d.skin.rest_x_W.size() / 3; ++i)
    d.rest_box_W.extend(d.skin.rest_x_W.segment<3>(3 * i));
  set_view(options.view);
  d.backend = backend ? std::move(backend) : make_offscreen_renderer(options.settings);
}

FaceRenderer::~FaceRenderer() = default;

Image FaceRenderer::render(const Eigen::VectorXd& x_W, const Iso3& X_WM) {
  static const std::vector<DrawMesh> none;
  return render(x_W, X_WM, none);
}

Image FaceRenderer::render(const Eigen::VectorXd& x_W, const Iso3& X_WM,
                           const std::vector<DrawMesh>& in_mouth) {
  Impl& d = *impl_;
  if (x_W.size() != d.skin.rest_x_W.size()) {
    throw std::invalid_argument("FaceRenderer: x_W has " + std::to_string(x_W.size()) +
                                " coordinates, the skin " + std::to_string(d.skin.rest_x_W.size()));
  }
  d.draw_list.clear();
  if (d.opt.show_skull) d.add_bones(d.bones.skull, d.opt.colours.bone, Iso3::Identity());
  if (d.opt.show_teeth) d.add_bones(d.bones.upper_teeth, d.opt.colours.teeth, Iso3::Identity());
  if (d.opt.show_mandible) d.add_bones(d.bones.mandible, d.opt.colours.bone, X_WM);
  if (d.opt.show_teeth) d.add_bones(d.bones.lower_teeth, d.opt.colours.teeth, X_WM);
  if (d.opt.show_tongue) d.add_bones(d.tongue, d.opt.colours.tongue, X_WM);
  if (d.opt.show_eyes) d.add_eyes();
  d.draw_list.insert(d.draw_list.end(), in_mouth.begin(), in_mouth.end());
  d.add_inner_layer(X_WM);
  d.add_skin(x_W);
  return d.backend->render(d.draw_list, d.camera, d.opt.width, d.opt.height);
}

void FaceRenderer::write_frame(const Eigen::VectorXd& x_W, const Iso3& X_WM,
                               const std::filesystem::path& png) {
  write_png(render(x_W, X_WM), png);
}

void FaceRenderer::set_view(FaceView view) {
  impl_->opt.view = view;
  const double aspect = double(impl_->opt.width) / double(impl_->opt.height);
  impl_->camera = face_camera(impl_->rest_box_W, view, aspect);
}

void FaceRenderer::set_camera(const Camera& camera) {
  impl_->camera = camera;
}
const Camera& FaceRenderer::camera() const {
  return impl_->camera;
}
void FaceRenderer::set_skin_style(MeshStyle style) {
  impl_->opt.skin_style = style;
}
const FaceRenderOptions& FaceRenderer::options() const {
  return impl_->opt;
}
const RendererInfo& FaceRenderer::info() const {
  return impl_->backend->info();
}
const std::vector<float>& FaceRenderer::lip_weight() const {
  return impl_->lip;
}

}  // namespace jawsim::render
