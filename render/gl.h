// The one place that includes the OpenGL API. libepoxy resolves functions at
// run time for whichever context is current (EGL or GLX), so the same code
// runs headless and in a window.
#pragma once

#include <epoxy/gl.h>
