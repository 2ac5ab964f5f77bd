// Writes a settled heap to a folder: heap.json, depth, colour, masks, camera, preview.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "mechsearch/sim/heap.h"

namespace mechsearch {

// the heap as JSON: objects, poses, target, visible fractions, timings, notes
nlohmann::json HeapToJson(const Heap& heap);
// the inverse of HeapToJson (exact when the JSON went through MessagePack, whose numbers keep
// every bit); throws nlohmann::json::exception or std::invalid_argument for a malformed one
Heap HeapFromJson(const nlohmann::json& j);
// intrinsics (K, size), world_from_camera (4x4, OpenCV frame), depth conventions
nlohmann::json CameraToJson(const Camera& camera);

// renders the heap and writes heap.json, depth.png (uint16 mm, 0 = no return), depth.npy
// (float32 m), rgb.png, modal.png (uint16 ids: 0 background/bin, k+1 object k),
// amodal/obj_K.png, camera.json and preview.png (target outlined) into dir.
void WriteHeapFiles(const std::filesystem::path& dir, HeapScene& scene, Renderer& renderer);

}  // namespace mechsearch
