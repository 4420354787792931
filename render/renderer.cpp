// SPDX-License-Identifier: MIT
// The GL side of the renderer. The context comes from gl_context.cpp; this file only uses core
// OpenGL 3.3 entry points, linked directly (libOSMesa exports them; an EGL replacement would
// link libOpenGL, which does too).
#include "render/renderer.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "render/gl_context.h"
#include "render/overlay.h"

namespace discsim::render {
namespace {

constexpr double kPi = std::numbers::pi;

// Shading shared by the beads and the pan, in eye space (camera at the origin looking along -z).
// Key light from the upper left behind the camera, a weaker fill from the right; the
// environment a metal reflects is a soft studio: bright above, dark below, with a softbox
// around the key light.
const char* kLightingGlsl = R"(
const vec3 kKey = normalize(vec3(-0.45, 0.65, 0.62));
const vec3 kFill = normalize(vec3(0.70, -0.15, 0.70));
vec3 environment(vec3 r) {
  float sky = smoothstep(-0.6, 0.9, r.y);
  float box = pow(max(dot(r, kKey), 0.0), 24.0);
  return vec3(0.05 + 0.55 * sky + 1.6 * box);
}
vec3 toDisplay(vec3 linear) { return pow(clamp(linear, 0.0, 1.0), vec3(1.0 / 2.2)); }
)";

const char* kSphereVertex = R"(#version 330 core
layout(location = 0) in vec2 aCorner;
layout(location = 1) in vec4 aSphere;  // world centre (m), radius (m)
layout(location = 2) in vec3 aColor;   // linear rgb
uniform mat4 uView;
uniform mat4 uProj;
out vec3 vCenter;
out float vRadius;
out vec3 vColor;
out vec3 vPoint;
void main() {
  vec3 c = (uView * vec4(aSphere.xyz, 1.0)).xyz;
  float r = aSphere.w;
  float d = length(c);
  // A quad through the centre, normal to the line of sight, holding the sphere's silhouette:
  // the cone of half-angle asin(r/d) cuts that plane in a circle of radius r d / sqrt(d^2 - r^2).
  vec3 w = -c / d;
  vec3 u = normalize(cross(abs(w.y) < 0.9 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0), w));
  vec3 v = cross(w, u);
  float h = 1.05 * r * d / sqrt(max(d * d - r * r, 1e-12));
  vPoint = c + h * (aCorner.x * u + aCorner.y * v);
  vCenter = c;
  vRadius = r;
  vColor = aColor;
  gl_Position = uProj * vec4(vPoint, 1.0);
}
)";

const char* kSphereFragment = R"(#version 330 core
in vec3 vCenter;
in float vRadius;
in vec3 vColor;
in vec3 vPoint;
uniform mat4 uProj;
uniform float uGloss;   // 1 = glass (photo), 0 = plastic (data colourings)
out vec4 fragColor;
LIGHTING
void main() {
  // The view ray through this pixel's centre against the exact sphere.
  vec3 dir = normalize(vPoint);
  float b = dot(dir, vCenter);
  float disc = b * b - dot(vCenter, vCenter) + vRadius * vRadius;
  if (disc < 0.0) discard;
  float t = b - sqrt(disc);
  vec3 p = t * dir;
  vec3 n = (p - vCenter) / vRadius;
  vec4 clip = uProj * vec4(p, 1.0);
  gl_FragDepth = 0.5 * (clip.z / clip.w) + 0.5;
  vec3 view = -dir;
  float nv = clamp(dot(n, view), 0.0, 1.0);
  float diffuse = 0.80 * max(dot(n, kKey), 0.0) + 0.30 * max(dot(n, kFill), 0.0);
  vec3 hKey = normalize(kKey + view);
  vec3 hFill = normalize(kFill + view);
  float shininess = mix(40.0, 180.0, uGloss);
  float spec = pow(max(dot(n, hKey), 0.0), shininess) + 0.4 * pow(max(dot(n, hFill), 0.0), shininess);
  vec3 color = vColor * (0.16 + diffuse);
  if (uGloss > 0.5) {
    // Glass: Fresnel reflection of the surroundings (Schlick, n = 1.5), a darker core where
    // the bead is seen through, and a sharp highlight.
    float fresnel = 0.04 + 0.96 * pow(1.0 - nv, 5.0);
    color = mix(color * (0.75 + 0.25 * nv), environment(reflect(dir, n)), 0.55 * fresnel);
    color += vec3(1.4 * spec);
  } else {
    color += vec3(0.35 * spec);
  }
  fragColor = vec4(toDisplay(color), 1.0);
}
)";

const char* kPanVertex = R"(#version 330 core
layout(location = 0) in vec3 aPos;     // pan frame (m)
layout(location = 1) in vec3 aNormal;  // pan frame
layout(location = 2) in float aPart;   // 0 base, 1 inner rim, 2 lip, 3 outer rim, 4 underside
uniform mat4 uModelView;
uniform mat4 uProj;
out vec3 vEye;
out vec3 vNormal;
out vec3 vPan;
flat out int vPartId;
void main() {
  vec4 eye = uModelView * vec4(aPos, 1.0);
  vEye = eye.xyz;
  vNormal = mat3(uModelView) * aNormal;
  vPan = aPos;
  vPartId = int(aPart + 0.5);
  gl_Position = uProj * eye;
}
)";

const char* kPanFragment = R"(#version 330 core
in vec3 vEye;
in vec3 vNormal;
in vec3 vPan;
flat in int vPartId;
uniform mat4 uModelView;
uniform float uSpin;    // spin angle (rad): the brushing marks turn with the pan
uniform int uCutaway;   // 1: the half with pan x > 0 is not drawn (side view)
out vec4 fragColor;
LIGHTING
float hash(float x) { return fract(sin(x * 12.9898) * 43758.5453); }
// Fine brushing marks: a band pattern along one coordinate, values around 0.
float brush(float s) {
  float i = floor(s);
  float f = fract(s);
  return mix(hash(i), hash(i + 1.0), f * f * (3.0 - 2.0 * f)) - 0.5;
}
void main() {
  if (uCutaway == 1 && vPan.x > 0.0) discard;
  vec3 n = normalize(vNormal);
  if (!gl_FrontFacing) n = -n;
  vec3 view = normalize(-vEye);
  float rho = length(vPan.xy);
  float phi = atan(vPan.y, vPan.x) - uSpin;
  // Brushing: concentric on the base (lathe-turned), circumferential rings on the rim. The
  // marks modulate brightness a little; the highlight is stretched across them (anisotropic,
  // Kajiya-Kay with the brushing direction as the tangent).
  float marks;
  vec3 tangentPan;
  if (vPartId == 0 || vPartId == 4) {
    marks = 0.6 * brush(rho * 9000.0) + 0.4 * brush(rho * 1300.0 + 3.0 * sin(phi * 3.0));
    tangentPan = rho > 1e-6 ? vec3(-vPan.y, vPan.x, 0.0) / rho : vec3(1.0, 0.0, 0.0);
  } else {
    marks = 0.6 * brush(vPan.z * 9000.0) + 0.4 * brush(vPan.z * 1100.0 + 2.0 * sin(phi * 2.0));
    tangentPan = rho > 1e-6 ? vec3(-vPan.y, vPan.x, 0.0) / rho : vec3(1.0, 0.0, 0.0);
  }
  vec3 tangent = normalize(mat3(uModelView) * tangentPan);
  vec3 steel = vec3(0.56, 0.57, 0.58) * (1.0 + 0.10 * marks);
  float diffuse = 0.55 * max(dot(n, kKey), 0.0) + 0.25 * max(dot(n, kFill), 0.0);
  vec3 hKey = normalize(kKey + view);
  float th = dot(tangent, hKey);
  float aniso = pow(sqrt(max(1.0 - th * th, 0.0)), 90.0) * max(dot(n, kKey), 0.0);
  vec3 reflected = environment(reflect(-view, n));
  vec3 color = steel * (0.12 + diffuse) + 0.30 * steel * reflected + vec3(0.45 * aniso);
  fragColor = vec4(toDisplay(color), 1.0);
}
)";

std::string withLighting(const char* source) {
  std::string s = source;
  if (const auto at = s.find("LIGHTING"); at != std::string::npos) s.replace(at, 8, kLightingGlsl);
  return s;
}

GLuint compile(GLenum type, const std::string& source) {
  const GLuint shader = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetShaderInfoLog(shader, sizeof log, nullptr, log);
    glDeleteShader(shader);
    throw ContextError(std::string("shader compilation failed: ") + log);
  }
  return shader;
}

GLuint link(const char* vertex, const char* fragment) {
  const GLuint vs = compile(GL_VERTEX_SHADER, withLighting(vertex));
  const GLuint fs = compile(GL_FRAGMENT_SHADER, withLighting(fragment));
  const GLuint program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {};
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    glDeleteProgram(program);
    throw ContextError(std::string("shader link failed: ") + log);
  }
  return program;
}

void setMatrix(GLuint program, const char* name, const Eigen::Matrix4d& m) {
  const Eigen::Matrix4f f = m.cast<float>();  // column-major, as GL wants
  glUniformMatrix4fv(glGetUniformLocation(program, name), 1, GL_FALSE, f.data());
}

/// The pan as triangles in the pan frame: position, normal, part (7 floats per vertex).
struct PanMesh {
  std::vector<float> vertices;  ///< x y z nx ny nz part, 7 floats each
  void add(const Eigen::Vector3d& p, const Eigen::Vector3d& n, int part) {
    vertices.insert(vertices.end(), {static_cast<float>(p.x()), static_cast<float>(p.y()),
                                     static_cast<float>(p.z()), static_cast<float>(n.x()),
                                     static_cast<float>(n.y()), static_cast<float>(n.z()),
                                     static_cast<float>(part)});
  }
  /// A surface of revolution about e3 from a profile: points (rho, z) with normals (n_rho, n_z).
  void revolve(const std::vector<Eigen::Vector2d>& profile,
               const std::vector<Eigen::Vector2d>& normals, int part, int segments) {
    for (int s = 0; s < segments; ++s) {
      const double a0 = 2 * kPi * s / segments, a1 = 2 * kPi * (s + 1) / segments;
      for (std::size_t k = 0; k + 1 < profile.size(); ++k) {
        auto at = [&](double a, std::size_t j, Eigen::Vector3d& p, Eigen::Vector3d& n) {
          const double c = std::cos(a), sn = std::sin(a);
          p = {profile[j].x() * c, profile[j].x() * sn, profile[j].y()};
          n = Eigen::Vector3d(normals[j].x() * c, normals[j].x() * sn, normals[j].y()).normalized();
        };
        Eigen::Vector3d p00, n00, p01, n01, p10, n10, p11, n11;
        at(a0, k, p00, n00);
        at(a0, k + 1, p01, n01);
        at(a1, k, p10, n10);
        at(a1, k + 1, p11, n11);
        add(p00, n00, part), add(p10, n10, part), add(p11, n11, part);
        add(p00, n00, part), add(p11, n11, part), add(p01, n01, part);
      }
    }
  }
};

PanMesh buildPan(const PanPose& pan) {
  // 720 segments: the polygon's sagitta R (1 - cos(pi/720)) is 1.7 um for R = 0.175 m, far
  // below a pixel at any view of the whole pan.
  constexpr int kSegments = 720;
  const double R = pan.radius, L = pan.depth, a = pan.lipRadius;
  const double base = 2.0 * a;  // the base plate is as thick as the rim
  PanMesh mesh;
  // Base, inner face: rings from the centre so that the fan has no sliver triangles.
  mesh.revolve({{0.0, 0.0}, {0.25 * R, 0.0}, {0.5 * R, 0.0}, {0.75 * R, 0.0}, {R, 0.0}},
               {{0, 1}, {0, 1}, {0, 1}, {0, 1}, {0, 1}}, 0, kSegments);
  // Inner rim, facing the axis.
  mesh.revolve({{R, 0.0}, {R, 0.5 * L}, {R, L}}, {{-1, 0}, {-1, 0}, {-1, 0}}, 1, kSegments);
  // The lip: a half torus (tube radius a about the circle rho = R + a, z = L), inner to outer.
  std::vector<Eigen::Vector2d> lip, lipNormals;
  for (int k = 0; k <= 16; ++k) {
    const double psi = kPi * (1.0 - k / 16.0);  // pi (facing the axis) .. 0 (facing out)
    lip.emplace_back(R + a + a * std::cos(psi), L + a * std::sin(psi));
    lipNormals.emplace_back(std::cos(psi), std::sin(psi));
  }
  mesh.revolve(lip, lipNormals, 2, kSegments);
  // Outer rim, facing out, down to the underside of the base.
  mesh.revolve({{R + 2 * a, L}, {R + 2 * a, -base}}, {{1, 0}, {1, 0}}, 3, kSegments);
  // Underside of the base.
  mesh.revolve({{R + 2 * a, -base}, {0.0, -base}}, {{0, -1}, {0, -1}}, 4, kSegments);
  return mesh;
}

}  // namespace

void validate(const RenderOptions& options) {
  if (options.width < 16 || options.height < 16 || options.width > 8192 || options.height > 8192)
    throw std::invalid_argument("image size " + std::to_string(options.width) + "x" +
                                std::to_string(options.height) + " out of range (16..8192 px)");
  if (!(options.speedMax >= 0.0) || !std::isfinite(options.speedMax))
    throw std::invalid_argument("speed scale maximum must be >= 0 m/s (0 = automatic)");
}

struct Renderer::Impl {
  OffscreenContext context;
  GLuint sphereProgram = 0, panProgram = 0;
  GLuint sphereVao = 0, cornerVbo = 0, instanceVbo = 0;
  GLuint panVao = 0, panVbo = 0;
  GLsizei panVertexCount = 0;
  PanPose meshPose;  ///< the dimensions the pan mesh was built for
  bool haveMesh = false;

  Impl() {
    context.bind(16, 16);
    sphereProgram = link(kSphereVertex, kSphereFragment);
    panProgram = link(kPanVertex, kPanFragment);
    // Spheres: a unit quad per instance.
    glGenVertexArrays(1, &sphereVao);
    glBindVertexArray(sphereVao);
    const float corners[8] = {-1, -1, 1, -1, -1, 1, 1, 1};
    glGenBuffers(1, &cornerVbo);
    glBindBuffer(GL_ARRAY_BUFFER, cornerVbo);
    glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
    glGenBuffers(1, &instanceVbo);
    glBindBuffer(GL_ARRAY_BUFFER, instanceVbo);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
    glVertexAttribDivisor(1, 1);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
                          reinterpret_cast<void*>(4 * sizeof(float)));
    glVertexAttribDivisor(2, 1);
    // Pan.
    glGenVertexArrays(1, &panVao);
    glBindVertexArray(panVao);
    glGenBuffers(1, &panVbo);
    glBindBuffer(GL_ARRAY_BUFFER, panVbo);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
                          reinterpret_cast<void*>(3 * sizeof(float)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 1, GL_FLOAT, GL_FALSE, 7 * sizeof(float),
                          reinterpret_cast<void*>(6 * sizeof(float)));
    glBindVertexArray(0);
    checkErrors("setting up");
  }

  ~Impl() {
    glDeleteBuffers(1, &cornerVbo);
    glDeleteBuffers(1, &instanceVbo);
    glDeleteBuffers(1, &panVbo);
    glDeleteVertexArrays(1, &sphereVao);
    glDeleteVertexArrays(1, &panVao);
    glDeleteProgram(sphereProgram);
    glDeleteProgram(panProgram);
  }

  static void checkErrors(const char* what) {
    const GLenum e = glGetError();
    if (e != GL_NO_ERROR) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "OpenGL error 0x%04x while %s", e, what);
      throw ContextError(buf);
    }
  }

  void updatePanMesh(const PanPose& pan) {
    if (haveMesh && meshPose.radius == pan.radius && meshPose.depth == pan.depth &&
        meshPose.lipRadius == pan.lipRadius)
      return;
    const PanMesh mesh = buildPan(pan);
    glBindBuffer(GL_ARRAY_BUFFER, panVbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.vertices.size() * sizeof(float)),
                 mesh.vertices.data(), GL_STATIC_DRAW);
    panVertexCount = static_cast<GLsizei>(mesh.vertices.size() / 7);
    meshPose = pan;
    haveMesh = true;
  }

  Image render(const Scene& scene, const RenderOptions& options) {
    scene.validate();
    validate(options);
    const Camera cam = makeCamera(scene.pan, options.camera, options.width, options.height);
    context.bind(options.width, options.height);
    glViewport(0, 0, options.width, options.height);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glClearColor(0.045f, 0.047f, 0.052f, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    const Eigen::Matrix4d view = cam.viewMatrix(), proj = cam.projectionMatrix();

    if (options.drawPan) {
      updatePanMesh(scene.pan);
      Eigen::Matrix4d model = Eigen::Matrix4d::Identity();
      model.block<3, 1>(0, 0) = scene.pan.across();
      model.block<3, 1>(0, 1) = scene.pan.upSlope();
      model.block<3, 1>(0, 2) = scene.pan.axis();
      model.block<3, 1>(0, 3) = scene.pan.origin;
      glUseProgram(panProgram);
      setMatrix(panProgram, "uModelView", view * model);
      setMatrix(panProgram, "uProj", proj);
      glUniform1f(glGetUniformLocation(panProgram, "uSpin"),
                  static_cast<float>(std::fmod(scene.pan.spinAngle, 2 * kPi)));
      glUniform1i(glGetUniformLocation(panProgram, "uCutaway"),
                  options.camera.view == View::Side ? 1 : 0);
      glBindVertexArray(panVao);
      glDrawArrays(GL_TRIANGLES, 0, panVertexCount);
    }

    const ColorScale scale = options.coloring == Coloring::Contacts
                                 ? contactScale()
                                 : speedScale(scene, options.speedMax);
    if (options.drawBeads && scene.size() > 0) {
      const auto colors = beadColors(scene, options.coloring, scale);
      std::vector<float> instances;
      instances.reserve(scene.size() * 7);
      for (std::size_t i = 0; i < scene.size(); ++i) {
        const Eigen::Vector3d& p = scene.position[i];
        instances.insert(
            instances.end(),
            {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()),
             static_cast<float>(scene.radius[i]), colors[i][0], colors[i][1], colors[i][2]});
      }
      glUseProgram(sphereProgram);
      setMatrix(sphereProgram, "uView", view);
      setMatrix(sphereProgram, "uProj", proj);
      glUniform1f(glGetUniformLocation(sphereProgram, "uGloss"),
                  options.coloring == Coloring::Photo ? 1.0f : 0.0f);
      glBindVertexArray(sphereVao);
      glBindBuffer(GL_ARRAY_BUFFER, instanceVbo);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(instances.size() * sizeof(float)),
                   instances.data(), GL_STREAM_DRAW);
      glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(scene.size()));
    }
    glBindVertexArray(0);
    checkErrors("drawing");
    Image image = context.readPixels();
    if (options.overlays) drawOverlays(image, scene, options.coloring, scale);
    return image;
  }
};

Renderer::Renderer() : impl_(std::make_unique<Impl>()) {}
Renderer::~Renderer() = default;

Image Renderer::render(const Scene& scene, const RenderOptions& options) {
  return impl_->render(scene, options);
}

std::string Renderer::description() const { return impl_->context.description(); }

std::vector<TextChunk> imageMetadata(const Scene& scene, const RenderOptions& options) {
  char time[64];
  std::snprintf(time, sizeof time, "%.6f", scene.time);
  std::vector<TextChunk> text = {
      {"Software", "discsim"},
      {"Title", std::string("discsim ") + viewName(options.camera.view) + " view, " +
                    coloringName(options.coloring) + " colouring, t = " + time + " s"},
      {"discsim.time_s", time},
      {"discsim.view", viewName(options.camera.view)},
      {"discsim.coloring", coloringName(options.coloring)},
      {"discsim.beads", std::to_string(scene.size())}};
  if (options.coloring == Coloring::Speed) {
    char max[64];
    std::snprintf(max, sizeof max, "%g", speedScale(scene, options.speedMax).max);
    text.emplace_back("discsim.speed_scale_max_mps", max);
  }
  text.insert(text.end(), scene.metadata.begin(), scene.metadata.end());
  return text;
}

void renderToPng(Renderer& renderer, const Scene& scene, const RenderOptions& options,
                 const std::filesystem::path& path) {
  writePng(path, renderer.render(scene, options), imageMetadata(scene, options));
}

}  // namespace discsim::render
