// SPDX-License-Identifier: GPL-3.0-or-later
// tinygltf's implementation (Debian libtinygltf-dev ships the header; its
// README.Debian asks for this one translation unit, or -ltinygltf). Compiled
// here without stb_image (sml's glTF files hold no images), with the system's
// nlohmann JSON. Users of <tiny_gltf.h> elsewhere (tests) define the same two
// TINYGLTF_NO_STB_* macros before including it.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#endif
#include <tiny_gltf.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif
