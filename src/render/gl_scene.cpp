#include "gl_scene.hpp"

#include "gl.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>

namespace jawsim::render::detail {

namespace {

// Lighting in the camera frame C (so both default views are lit alike): a key light
// from the upper left in front, a weak fill from the lower right, ambient, and a little
// Blinn-Phong specular from the key light. Two-sided: a back face is lit with its
// normal flipped.
//   colour = base (ka + kd_key max(n.l_key, 0) + kd_fill max(n.l_fill, 0))
//            + ks max(n.h, 0)^40,   h = unit(l_key + v), v toward the eye.
// Skin (u_shaded 2) is not a plastic: light scattered under its surface comes out
// beyond where it went in, so its diffuse term is wrapped round the terminator,
//   d_wrap = max((n.l + a) / (1 + a), 0),  a = 0.45,
// and the light gained over the plain max(n.l, 0) comes out reddened (blood absorbs
// the blue and green on the longer path): + (d_wrap - d) (0.30, 0.08, 0.05) base; its
// sheen is weaker and broader (0.05 max(n.h, 0)^16). A back face of the skin is the
// inside of the mouth: dark red, darker the more it faces away from the eye.
// Glossy meshes (u_shaded 3, the eyes) are wet: the plain diffuse term and a small,
// bright Blinn-Phong highlight of each light, 0.9 max(n.h_key, 0)^90 +
// 0.3 max(n.h_fill, 0)^90 (exponent 90: the highlight is about 7 deg of the eyeball
// across, 1.5 mm on a 12 mm eye), the catch light that makes an eye look alive.
constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_p_M;
layout(location = 1) in vec3 a_n_M;
layout(location = 2) in vec4 a_rgba;
layout(location = 3) in float a_mix;
uniform mat4 u_X_CM;  // camera from mesh; rigid, so its 3x3 part also maps normals
uniform mat4 u_P;     // clip from camera
out vec3 v_p_C;
out vec3 v_n_C;
out vec4 v_rgba;
centroid out float v_mix;
void main() {
  vec4 p_C = u_X_CM * vec4(a_p_M, 1.0);
  v_p_C = p_C.xyz;
  v_n_C = mat3(u_X_CM) * a_n_M;
  v_rgba = a_rgba;
  v_mix = a_mix;
  gl_Position = u_P * p_C;
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 v_p_C;
in vec3 v_n_C;
in vec4 v_rgba;
centroid in float v_mix;
uniform int u_shaded;
uniform int u_mix_on;     // DrawMesh::vertex_mix_field given
uniform vec3 u_mix_rgb;   // DrawMesh::mix_colour
uniform vec2 u_mix_edges; // DrawMesh::mix_edges
out vec4 o_rgba;
const vec3 kKey = vec3(-0.3578, 0.4600, 0.8126);   // unit(-0.35, 0.45, 0.795)
const vec3 kFill = vec3(0.7276, -0.1819, 0.6614);  // unit(0.6, -0.15, 0.545)
void main() {
  vec4 base = v_rgba;
  if (u_mix_on != 0)
    base.rgb = mix(u_mix_rgb, base.rgb, smoothstep(u_mix_edges.x, u_mix_edges.y, v_mix));
  if (u_shaded == 0) {
    o_rgba = base;
    return;
  }
  vec3 n = normalize(v_n_C);
  if (!gl_FrontFacing) n = -n;
  vec3 v = normalize(-v_p_C);
  if (u_shaded == 2 && !gl_FrontFacing) {
    o_rgba = vec4(vec3(0.20, 0.05, 0.05) * (0.35 + 0.65 * abs(dot(n, v))), base.a);
    return;
  }
  float key = max(dot(n, kKey), 0.0);
  float fill = max(dot(n, kFill), 0.0);
  float spec = key > 0.0 ? pow(max(dot(n, normalize(kKey + v)), 0.0), 40.0) : 0.0;
  vec3 c;
  if (u_shaded == 3) {
    float fill_on = fill > 0.0 ? 1.0 : 0.0;
    float glint = (key > 0.0 ? 0.9 * pow(max(dot(n, normalize(kKey + v)), 0.0), 90.0) : 0.0) +
                  0.3 * fill_on * pow(max(dot(n, normalize(kFill + v)), 0.0), 90.0);
    c = base.rgb * (0.24 + 0.68 * key + 0.22 * fill) + vec3(glint);
  } else if (u_shaded == 2) {
    const float a = 0.45;
    float key_w = max((dot(n, kKey) + a) / (1.0 + a), 0.0);
    float fill_w = max((dot(n, kFill) + a) / (1.0 + a), 0.0);
    float sheen = pow(max(dot(n, normalize(kKey + v)), 0.0), 16.0);
    c = base.rgb * (0.20 + 0.66 * key_w + 0.22 * fill_w) +
        base.rgb * vec3(0.30, 0.08, 0.05) * (key_w - key) * 2.0 + vec3(0.05 * sheen);
  } else {
    c = base.rgb * (0.24 + 0.68 * key + 0.22 * fill) + vec3(0.10 * spec);
  }
  o_rgba = vec4(min(c, vec3(1.0)), base.a);
}
)";

constexpr int kFloatsPerVertex = 11;  // p_M (3), n_M (3), rgba (4), mix field (1)

void check_gl(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", static_cast<unsigned>(e));
    throw std::runtime_error(std::string("render: GL error ") + code + " in " + where);
  }
}

GLuint compile(GLenum kind, const char* source) {
  const GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = GL_FALSE;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {0};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw std::runtime_error(std::string("render: shader compile failed: ") + log);
  }
  return s;
}

GLuint link_program() {
  const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
  const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
  const GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = GL_FALSE;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[2048] = {0};
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    glDeleteProgram(p);
    throw std::runtime_error(std::string("render: shader link failed: ") + log);
  }
  return p;
}

// A framebuffer object with a colour and (optionally) a depth renderbuffer.
struct Target {
  GLuint fbo = 0, colour = 0, depth = 0;
};

void destroy(Target& t) {
  if (t.depth != 0) glDeleteRenderbuffers(1, &t.depth);
  if (t.colour != 0) glDeleteRenderbuffers(1, &t.colour);
  if (t.fbo != 0) glDeleteFramebuffers(1, &t.fbo);
  t = Target{};
}

GLuint make_renderbuffer(GLenum format, int w, int h, int samples) {
  GLuint rb = 0;
  glGenRenderbuffers(1, &rb);
  glBindRenderbuffer(GL_RENDERBUFFER, rb);
  if (samples > 0) {
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
  } else {
    glRenderbufferStorage(GL_RENDERBUFFER, format, w, h);
  }
  return rb;
}

// Builds t at w x h; false (GL errors cleared) when the GL refuses it.
bool make_target(Target& t, int w, int h, int samples, bool with_depth) {
  glGenFramebuffers(1, &t.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
  t.colour = make_renderbuffer(GL_RGBA8, w, h, samples);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t.colour);
  if (with_depth) {
    t.depth = make_renderbuffer(GL_DEPTH_COMPONENT24, w, h, samples);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth);
  }
  const bool complete = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  bool clean = true;
  while (glGetError() != GL_NO_ERROR) clean = false;
  return complete && clean;
}

// GL objects and CPU scratch of one draw-list entry, reused frame to frame.
struct Slot {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizeiptr vbo_bytes = 0, ebo_bytes = 0;
  std::vector<float> vertices;
  std::vector<GLuint> indices;
  std::vector<Eigen::Vector3f> normals;
  std::vector<std::array<int, 2>> edges;
  std::vector<float> depth;  // camera-frame z of triangle centroids (translucent)
  std::vector<int> order;
  double mean_z_C = 0.0;  // camera-frame z of the vertex mean: larger = nearer
};

void create(Slot& s) {
  glGenVertexArrays(1, &s.vao);
  glGenBuffers(1, &s.vbo);
  glGenBuffers(1, &s.ebo);
  glBindVertexArray(s.vao);
  glBindBuffer(GL_ARRAY_BUFFER, s.vbo);
  const GLsizei stride = kFloatsPerVertex * sizeof(float);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(6 * sizeof(float)));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 1, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<const void*>(10 * sizeof(float)));
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, s.ebo);  // element binding is VAO state
  glBindVertexArray(0);
}

void release(Slot& s) {
  glDeleteBuffers(1, &s.ebo);
  glDeleteBuffers(1, &s.vbo);
  glDeleteVertexArrays(1, &s.vao);
}

// Uploads into a buffer, growing it only when the data no longer fits.
void upload(GLenum target, const void* data, GLsizeiptr bytes, GLsizeiptr& capacity) {
  if (bytes > capacity) {
    glBufferData(target, bytes, data, GL_STREAM_DRAW);
    capacity = bytes;
  } else if (bytes > 0) {
    glBufferSubData(target, 0, bytes, data);
  }
}

bool needs_normals(const DrawMesh& m) {
  return m.shaded && m.style != MeshStyle::kWireframe;
}

// Interleaved p_M, n_M, rgba per vertex; alpha 1 unless translucent.
void fill_vertices(const DrawMesh& m, Slot& s) {
  if (needs_normals(m)) area_weighted_normals(m, s.normals);
  const float alpha = m.style == MeshStyle::kTranslucent ? m.colour.w() : 1.0f;
  s.vertices.resize(static_cast<std::size_t>(m.vertex_count) * kFloatsPerVertex);
  for (int i = 0; i < m.vertex_count; ++i) {
    float* v = s.vertices.data() + static_cast<std::size_t>(i) * kFloatsPerVertex;
    for (int k = 0; k < 3; ++k) v[k] = static_cast<float>(m.positions[3 * i + k]);
    const Eigen::Vector3f n =
        needs_normals(m) ? s.normals[i] : Eigen::Vector3f(Eigen::Vector3f::UnitZ());
    const Eigen::Vector3f c =
        m.vertex_colours ? m.vertex_colours[i] : Eigen::Vector3f(m.colour.head<3>());
    for (int k = 0; k < 3; ++k) v[3 + k] = n[k];
    for (int k = 0; k < 3; ++k) v[6 + k] = c[k];
    v[9] = alpha;
    v[10] = m.vertex_mix_field ? m.vertex_mix_field[i] : 0.0f;
  }
}

// Camera-frame depth z_C = r . p_M + t of a point, from X_CM's third row (r, t).
double depth_of(const Iso3& X_CM, const Eigen::Vector3d& p_M) {
  return X_CM.linear().row(2).dot(p_M) + X_CM.translation().z();
}

// Triangles far to near (most negative z_C first): back-to-front blending.
void sorted_triangles(const DrawMesh& m, const Iso3& X_CM, Slot& s) {
  s.depth.resize(static_cast<std::size_t>(m.triangle_count));
  s.order.resize(s.depth.size());
  for (int k = 0; k < m.triangle_count; ++k) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int v : m.triangles[k]) sum += Eigen::Map<const Eigen::Vector3d>(m.positions + 3 * v);
    s.depth[k] = static_cast<float>(depth_of(X_CM, sum / 3.0));
  }
  std::iota(s.order.begin(), s.order.end(), 0);
  std::sort(s.order.begin(), s.order.end(), [&](int a, int b) { return s.depth[a] < s.depth[b]; });
  s.indices.clear();
  for (int k : s.order)
    for (int v : m.triangles[k]) s.indices.push_back(static_cast<GLuint>(v));
}

void fill_indices(const DrawMesh& m, const Iso3& X_CM, Slot& s) {
  s.indices.clear();
  if (m.style == MeshStyle::kWireframe) {
    unique_edges(m, s.edges);
    for (const auto& e : s.edges) {
      s.indices.push_back(static_cast<GLuint>(e[0]));
      s.indices.push_back(static_cast<GLuint>(e[1]));
    }
  } else if (m.style == MeshStyle::kTranslucent) {
    sorted_triangles(m, X_CM, s);
  } else {
    for (int k = 0; k < m.triangle_count; ++k)
      for (int v : m.triangles[k]) s.indices.push_back(static_cast<GLuint>(v));
  }
}

Eigen::Vector3d vertex_mean(const DrawMesh& m) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < m.vertex_count; ++i)
    sum += Eigen::Map<const Eigen::Vector3d>(m.positions + 3 * i);
  return m.vertex_count > 0 ? Eigen::Vector3d(sum / m.vertex_count) : sum;
}

}  // namespace

struct GlScene::Impl {
  RenderSettings settings;
  GLuint program = 0;
  GLint u_X_CM = -1, u_P = -1, u_shaded = -1;
  GLint u_mix_on = -1, u_mix_rgb = -1, u_mix_edges = -1;
  Target draw_target, resolve_target;  // drawn (MSAA or supersampled), final size
  int width = 0, height = 0;
  int msaa = 0, ss = 1;
  std::vector<Slot> slots;
  std::vector<std::uint8_t> readback;

  explicit Impl(const RenderSettings& s);
  ~Impl();
  void resize(int w, int h);
  void prepare(const DrawMesh& m, const Iso3& X_CW, Slot& s);
  void draw_slot(const DrawMesh& m, const Iso3& X_CW, const Slot& s);
  void draw_passes(const std::vector<DrawMesh>& meshes, const Iso3& X_CW);
  Image read_back();
};

GlScene::Impl::Impl(const RenderSettings& s) : settings(s) {
  program = link_program();
  u_X_CM = glGetUniformLocation(program, "u_X_CM");
  u_P = glGetUniformLocation(program, "u_P");
  u_shaded = glGetUniformLocation(program, "u_shaded");
  u_mix_on = glGetUniformLocation(program, "u_mix_on");
  u_mix_rgb = glGetUniformLocation(program, "u_mix_rgb");
  u_mix_edges = glGetUniformLocation(program, "u_mix_edges");
  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  msaa = std::clamp(settings.msaa_samples, 0, static_cast<int>(max_samples));
  ss = msaa > 0 ? 1 : std::max(1, settings.supersample);
  resize(16, 16);  // probes MSAA: falls back to supersampling if refused
  check_gl("setup");
}

GlScene::Impl::~Impl() {
  for (Slot& s : slots) release(s);
  destroy(draw_target);
  destroy(resolve_target);
  glDeleteProgram(program);
}

void GlScene::Impl::resize(int w, int h) {
  if (w == width && h == height) return;
  destroy(draw_target);
  destroy(resolve_target);
  if (msaa > 0 && !make_target(draw_target, w, h, msaa, true)) {
    destroy(draw_target);  // MSAA refused: supersample instead
    msaa = 0;
    ss = std::max(2, settings.supersample);
  }
  if (msaa == 0) {
    GLint max_size = 0;
    glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
    while (ss > 1 && std::max(w, h) * ss > max_size) --ss;
    if (!make_target(draw_target, w * ss, h * ss, 0, true)) {
      throw std::runtime_error("render: cannot create a " + std::to_string(w * ss) + " x " +
                               std::to_string(h * ss) + " framebuffer");
    }
  }
  if (!make_target(resolve_target, w, h, 0, false)) {
    throw std::runtime_error("render: cannot create a " + std::to_string(w) + " x " +
                             std::to_string(h) + " framebuffer");
  }
  width = w;
  height = h;
}

void GlScene::Impl::prepare(const DrawMesh& m, const Iso3& X_CW, Slot& s) {
  if ((m.vertex_count > 0 && m.positions == nullptr) ||
      (m.triangle_count > 0 && m.triangles == nullptr) || m.vertex_count < 0 ||
      m.triangle_count < 0) {
    throw std::invalid_argument("render: DrawMesh with null arrays or negative counts");
  }
  const Iso3 X_CM = X_CW * m.X_WM;
  fill_vertices(m, s);
  fill_indices(m, X_CM, s);
  s.mean_z_C = depth_of(X_CM, vertex_mean(m));
  glBindVertexArray(s.vao);
  glBindBuffer(GL_ARRAY_BUFFER, s.vbo);
  upload(GL_ARRAY_BUFFER, s.vertices.data(),
         static_cast<GLsizeiptr>(s.vertices.size() * sizeof(float)), s.vbo_bytes);
  upload(GL_ELEMENT_ARRAY_BUFFER, s.indices.data(),
         static_cast<GLsizeiptr>(s.indices.size() * sizeof(GLuint)), s.ebo_bytes);
}

void GlScene::Impl::draw_slot(const DrawMesh& m, const Iso3& X_CW, const Slot& s) {
  if (s.indices.empty()) return;
  const Eigen::Matrix4f X_CM = (X_CW * m.X_WM).matrix().cast<float>();
  glUniformMatrix4fv(u_X_CM, 1, GL_FALSE, X_CM.data());  // Eigen is column-major, like GL
  const bool lit = m.shaded && m.style != MeshStyle::kWireframe;
  glUniform1i(u_shaded, lit ? (m.skin ? 2 : m.glossy ? 3 : 1) : 0);
  glUniform1i(u_mix_on, m.vertex_mix_field != nullptr ? 1 : 0);
  glUniform3fv(u_mix_rgb, 1, m.mix_colour.data());
  glUniform2fv(u_mix_edges, 1, m.mix_edges.data());
  glBindVertexArray(s.vao);
  const GLenum mode = m.style == MeshStyle::kWireframe ? GL_LINES : GL_TRIANGLES;
  glDrawElements(mode, static_cast<GLsizei>(s.indices.size()), GL_UNSIGNED_INT, nullptr);
}

// Opaque, then wireframe (both writing depth), then translucent far to near without
// depth writes, blended over what is already there.
void GlScene::Impl::draw_passes(const std::vector<DrawMesh>& meshes, const Iso3& X_CW) {
  std::vector<int> translucent;
  for (MeshStyle pass : {MeshStyle::kOpaque, MeshStyle::kWireframe}) {
    for (std::size_t i = 0; i < meshes.size(); ++i)
      if (meshes[i].style == pass) draw_slot(meshes[i], X_CW, slots[i]);
  }
  for (std::size_t i = 0; i < meshes.size(); ++i)
    if (meshes[i].style == MeshStyle::kTranslucent) translucent.push_back(static_cast<int>(i));
  std::sort(translucent.begin(), translucent.end(),
            [&](int a, int b) { return slots[a].mean_z_C < slots[b].mean_z_C; });
  glDepthMask(GL_FALSE);
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  for (int i : translucent) draw_slot(meshes[i], X_CW, slots[i]);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
}

// Resolves (MSAA) or box-filters (supersampling, linear blit at exactly s:1) into the
// final-size target, reads it and flips GL's bottom-up rows into the top-down Image.
Image GlScene::Impl::read_back() {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, draw_target.fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_target.fbo);
  glBlitFramebuffer(0, 0, width * ss, height * ss, 0, 0, width, height, GL_COLOR_BUFFER_BIT,
                    ss > 1 ? GL_LINEAR : GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_target.fbo);
  glReadBuffer(GL_COLOR_ATTACHMENT0);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  readback.resize(row * static_cast<std::size_t>(height));
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, readback.data());
  check_gl("read-back");
  Image image(width, height);
  for (int y = 0; y < height; ++y) {
    std::memcpy(image.pixel(0, y), readback.data() + row * static_cast<std::size_t>(height - 1 - y),
                row);
  }
  return image;
}

GlScene::GlScene(const RenderSettings& settings) : impl_(std::make_unique<Impl>(settings)) {}
GlScene::~GlScene() = default;
int GlScene::msaa_samples() const {
  return impl_->msaa;
}
int GlScene::supersample() const {
  return impl_->ss;
}

Image GlScene::draw(const std::vector<DrawMesh>& meshes, const Camera& camera, int width,
                    int height) {
  if (width <= 0 || height <= 0) {
    throw std::invalid_argument("render: image size must be positive, got " +
                                std::to_string(width) + " x " + std::to_string(height));
  }
  Impl& d = *impl_;
  d.resize(width, height);
  while (d.slots.size() < meshes.size()) create(d.slots.emplace_back());
  const Iso3 X_CW = camera.X_WC().inverse();
  glBindFramebuffer(GL_FRAMEBUFFER, d.draw_target.fbo);
  glViewport(0, 0, width * d.ss, height * d.ss);
  const Eigen::Vector3f& bg = d.settings.background;
  glClearColor(bg.x(), bg.y(), bg.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);  // two-sided: open sheets are seen from both sides
  glUseProgram(d.program);
  const Eigen::Matrix4f P = camera.projection(double(width) / double(height)).cast<float>();
  glUniformMatrix4fv(d.u_P, 1, GL_FALSE, P.data());
  for (std::size_t i = 0; i < meshes.size(); ++i) d.prepare(meshes[i], X_CW, d.slots[i]);
  d.draw_passes(meshes, X_CW);
  check_gl("draw");
  return d.read_back();
}

}  // namespace jawsim::render::detail
