#include "nn/action_codec.h"
