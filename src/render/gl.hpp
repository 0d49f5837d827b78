#pragma once
// The GL headers, in one place. libOSMesa exports every GL entry point up to 4.5 itself
// (checked with nm -D: glGenVertexArrays, glRenderbufferStorageMultisample,
// glBlitFramebuffer, ...), so the prototypes of glext.h are enough and link against it
// directly: no loader, no OSMesaGetProcAddress. An EGL back end would do the same with
// libGL / libOpenGL or use eglGetProcAddress.
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/gl.h>
#include <GL/glext.h>
