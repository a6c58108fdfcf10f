// Reading a texture (draw_list.hpp's Texture) from an image file.
#pragma once

#include <memory>
#include <string>

#include "servosim/render/draw_list.hpp"

namespace servosim::render {

// Decodes a PNG or JPEG file (grey, RGB or RGBA; alpha dropped, 16 bits
// scaled to 8) into an RGB8 Texture spanning `size` metres (0: the whole
// face). Throws RenderError "cannot read texture 'PATH': ..." saying why.
std::shared_ptr<const Texture> load_texture(const std::string& path, double size);

}  // namespace servosim::render
