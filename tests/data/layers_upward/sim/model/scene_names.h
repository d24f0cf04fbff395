// A fixture for the layer check (CTest layers_refuse_an_upward_include): a model header that
// includes a task header, which cmake/check_layers.cmake must refuse. Never compiled.
#pragma once

#include "sim/task/env.h"
