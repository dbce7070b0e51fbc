// Prelude shared by every kernel. The host passes -D options from device queries (see
// device_build_options in host/cl/runtime.cpp); these are the defaults when an option is absent.
#ifndef MPU_CONFIG_H
#define MPU_CONFIG_H

#ifndef MPU_DEVICE_IS_GPU
#define MPU_DEVICE_IS_GPU 0
#endif

#endif
