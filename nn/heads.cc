#include "nn/heads.h"
