#include "model_loader.h"

namespace uamp::proto::detail {

ModelLoader DefaultModelLoader() { return {}; }

}  // namespace uamp::proto::detail
