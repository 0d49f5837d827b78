#pragma once
// The GL and OSMesa entry points, in one place, resolved at run time.
//
// libOSMesa is opened with dlopen when the first renderer is made, not linked: linking
// it loads Mesa's llvmpipe and with it libLLVM (362k relative relocations and its static
// constructors) into every jawsim process, which cost 69 ms of CPU at each start
// (`perf stat` of an empty program linked with -lOSMesa against one without: 69 against
// 2.4 ms) in runs that never render and in every test process. libOSMesa exports every
// GL entry point up to 4.5 itself (nm -D: glGenVertexArrays, glBlitFramebuffer, ...), so
// one dlsym per function is the whole loader; an EGL back end would use
// eglGetProcAddress the same way.
//
// Call sites keep the GL names: below the table each name is a macro for its pointer in
// g_gl, and a function missing from JAWSIM_GL_ENTRY_POINTS is an undefined symbol at link
// time (the prototypes stay declared, and nothing links libOSMesa).
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

// Every entry point the renderer calls.
#define JAWSIM_GL_ENTRY_POINTS(X)     \
  X(OSMesaCreateContextAttribs)       \
  X(OSMesaDestroyContext)             \
  X(OSMesaMakeCurrent)                \
  X(glAttachShader)                   \
  X(glBindBuffer)                     \
  X(glBindFramebuffer)                \
  X(glBindRenderbuffer)               \
  X(glBindVertexArray)                \
  X(glBlendFuncSeparate)              \
  X(glBlitFramebuffer)                \
  X(glBufferData)                     \
  X(glBufferSubData)                  \
  X(glCheckFramebufferStatus)         \
  X(glClear)                          \
  X(glClearColor)                     \
  X(glCompileShader)                  \
  X(glCreateProgram)                  \
  X(glCreateShader)                   \
  X(glDeleteBuffers)                  \
  X(glDeleteFramebuffers)             \
  X(glDeleteProgram)                  \
  X(glDeleteRenderbuffers)            \
  X(glDeleteShader)                   \
  X(glDeleteVertexArrays)             \
  X(glDepthFunc)                      \
  X(glDepthMask)                      \
  X(glDisable)                        \
  X(glDrawElements)                   \
  X(glEnable)                         \
  X(glEnableVertexAttribArray)        \
  X(glFramebufferRenderbuffer)        \
  X(glGenBuffers)                     \
  X(glGenFramebuffers)                \
  X(glGenRenderbuffers)               \
  X(glGenVertexArrays)                \
  X(glGetError)                       \
  X(glGetIntegerv)                    \
  X(glGetProgramInfoLog)              \
  X(glGetProgramiv)                   \
  X(glGetShaderInfoLog)               \
  X(glGetShaderiv)                    \
  X(glGetString)                      \
  X(glGetUniformLocation)             \
  X(glLinkProgram)                    \
  X(glPixelStorei)                    \
  X(glReadBuffer)                     \
  X(glReadPixels)                     \
  X(glRenderbufferStorage)            \
  X(glRenderbufferStorageMultisample) \
  X(glShaderSource)                   \
  X(glUniform1i)                      \
  X(glUniform2fv)                     \
  X(glUniform3fv)                     \
  X(glUniformMatrix4fv)               \
  X(glUseProgram)                     \
  X(glVertexAttribPointer)            \
  X(glViewport)

namespace jawsim::render::detail {

/// The resolved entry points (load_gl() fills them).
struct GlApi {
#define JAWSIM_GL_MEMBER(name) decltype(&::name) name = nullptr;
  JAWSIM_GL_ENTRY_POINTS(JAWSIM_GL_MEMBER)
#undef JAWSIM_GL_MEMBER
};

extern GlApi g_gl;

/// Opens libOSMesa and resolves every entry point, the first time; later calls return
/// at once. Throws std::runtime_error naming the library, or the missing function, with
/// the Debian package to install.
void load_gl();

}  // namespace jawsim::render::detail

#ifndef JAWSIM_GL_LOADER
#define OSMesaCreateContextAttribs ::jawsim::render::detail::g_gl.OSMesaCreateContextAttribs
#define OSMesaDestroyContext ::jawsim::render::detail::g_gl.OSMesaDestroyContext
#define OSMesaMakeCurrent ::jawsim::render::detail::g_gl.OSMesaMakeCurrent
#define glAttachShader ::jawsim::render::detail::g_gl.glAttachShader
#define glBindBuffer ::jawsim::render::detail::g_gl.glBindBuffer
#define glBindFramebuffer ::jawsim::render::detail::g_gl.glBindFramebuffer
#define glBindRenderbuffer ::jawsim::render::detail::g_gl.glBindRenderbuffer
#define glBindVertexArray ::jawsim::render::detail::g_gl.glBindVertexArray
#define glBlendFuncSeparate ::jawsim::render::detail::g_gl.glBlendFuncSeparate
#define glBlitFramebuffer ::jawsim::render::detail::g_gl.glBlitFramebuffer
#define glBufferData ::jawsim::render::detail::g_gl.glBufferData
#define glBufferSubData ::jawsim::render::detail::g_gl.glBufferSubData
#define glCheckFramebufferStatus ::jawsim::render::detail::g_gl.glCheckFramebufferStatus
#define glClear ::jawsim::render::detail::g_gl.glClear
#define glClearColor ::jawsim::render::detail::g_gl.glClearColor
#define glCompileShader ::jawsim::render::detail::g_gl.glCompileShader
#define glCreateProgram ::jawsim::render::detail::g_gl.glCreateProgram
#define glCreateShader ::jawsim::render::detail::g_gl.glCreateShader
#define glDeleteBuffers ::jawsim::render::detail::g_gl.glDeleteBuffers
#define glDeleteFramebuffers ::jawsim::render::detail::g_gl.glDeleteFramebuffers
#define glDeleteProgram ::jawsim::render::detail::g_gl.glDeleteProgram
#define glDeleteRenderbuffers ::jawsim::render::detail::g_gl.glDeleteRenderbuffers
#define glDeleteShader ::jawsim::render::detail::g_gl.glDeleteShader
#define glDeleteVertexArrays ::jawsim::render::detail::g_gl.glDeleteVertexArrays
#define glDepthFunc ::jawsim::render::detail::g_gl.glDepthFunc
#define glDepthMask ::jawsim::render::detail::g_gl.glDepthMask
#define glDisable ::jawsim::render::detail::g_gl.glDisable
#define glDrawElements ::jawsim::render::detail::g_gl.glDrawElements
#define glEnable ::jawsim::render::detail::g_gl.glEnable
#define glEnableVertexAttribArray ::jawsim::render::detail::g_gl.glEnableVertexAttribArray
#define glFramebufferRenderbuffer ::jawsim::render::detail::g_gl.glFramebufferRenderbuffer
#define glGenBuffers ::jawsim::render::detail::g_gl.glGenBuffers
#define glGenFramebuffers ::jawsim::render::detail::g_gl.glGenFramebuffers
#define glGenRenderbuffers ::jawsim::render::detail::g_gl.glGenRenderbuffers
#define glGenVertexArrays ::jawsim::render::detail::g_gl.glGenVertexArrays
#define glGetError ::jawsim::render::detail::g_gl.glGetError
#define glGetIntegerv ::jawsim::render::detail::g_gl.glGetIntegerv
#define glGetProgramInfoLog ::jawsim::render::detail::g_gl.glGetProgramInfoLog
#define glGetProgramiv ::jawsim::render::detail::g_gl.glGetProgramiv
#define glGetShaderInfoLog ::jawsim::render::detail::g_gl.glGetShaderInfoLog
#define glGetShaderiv ::jawsim::render::detail::g_gl.glGetShaderiv
#define glGetString ::jawsim::render::detail::g_gl.glGetString
#define glGetUniformLocation ::jawsim::render::detail::g_gl.glGetUniformLocation
#define glLinkProgram ::jawsim::render::detail::g_gl.glLinkProgram
#define glPixelStorei ::jawsim::render::detail::g_gl.glPixelStorei
#define glReadBuffer ::jawsim::render::detail::g_gl.glReadBuffer
#define glReadPixels ::jawsim::render::detail::g_gl.glReadPixels
#define glRenderbufferStorage ::jawsim::render::detail::g_gl.glRenderbufferStorage
#define glRenderbufferStorageMultisample \
  ::jawsim::render::detail::g_gl.glRenderbufferStorageMultisample
#define glShaderSource ::jawsim::render::detail::g_gl.glShaderSource
#define glUniform1i ::jawsim::render::detail::g_gl.glUniform1i
#define glUniform2fv ::jawsim::render::detail::g_gl.glUniform2fv
#define glUniform3fv ::jawsim::render::detail::g_gl.glUniform3fv
#define glUniformMatrix4fv ::jawsim::render::detail::g_gl.glUniformMatrix4fv
#define glUseProgram ::jawsim::render::detail::g_gl.glUseProgram
#define glVertexAttribPointer ::jawsim::render::detail::g_gl.glVertexAttribPointer
#define glViewport ::jawsim::render::detail::g_gl.glViewport
#endif
