#include "nn/conv.h"
