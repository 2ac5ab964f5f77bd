// The built-in object set: procedurally generated household-sized objects.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "mechsearch/models/object_model.h"

namespace mechsearch {

// the shape families of the built-in set (README: Objects lists their sizes and shares)
const std::vector<std::string>& ProceduralFamilies();

// a family's share of the built-in set
struct FamilyShare {
  std::string family;
  double share = 0;  // 0..1; the shares sum to 1
};
const std::vector<FamilyShare>& ProceduralFamilyShares();

// the family of object `index`: every block of 100 consecutive indices holds each family
// in its share (100 x share objects), spread through the block
const std::string& ProceduralFamilyOf(int index);

// generates object `index` of the set with `seed`: a pure function of (seed, index), of
// family ProceduralFamilyOf(index).
ObjectModel GenerateObject(uint64_t seed, int index);

// generates `count` objects into DIR (index + object files), using `workers` threads.
// progress(done, total) is called from the calling thread. Output is identical for any
// number of workers.
void GenerateObjectSet(const std::filesystem::path& dir, int count, uint64_t seed, int workers,
                       const std::function<void(int, int)>& progress = {});

// the default object set: 1600 objects from seed 0, generated once into the user cache
// ($MECHSEARCH_CACHE, else $XDG_CACHE_HOME/mechsearch, else ~/.cache/mechsearch) and
// reused. Returns its folder.
std::filesystem::path BuiltinObjectSetDir(int workers = 0);

}  // namespace mechsearch
