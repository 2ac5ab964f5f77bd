// A folder of objects on disk: an index plus one file per object.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "mechsearch/models/object_model.h"

namespace mechsearch {

// summary of one object as listed in the set's index.
struct ObjectSummary {
  std::string name;
  std::string family;
  std::string source;
  double mass = 0.0;
  double longest_side = 0.0;
  int hull_count = 0;
  double hull_volume_ratio = 0.0;  // summed hull volume / mesh volume
};

// an object set: DIR/objects.json (the index) and DIR/objects/NAME.msgpack.
// Objects load from disk on demand. Copyable and movable; const methods are thread-safe.
class ObjectSet {
 public:
  // opens DIR; throws std::runtime_error naming DIR and the reason when it is not a set.
  static ObjectSet Open(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  const std::vector<ObjectSummary>& summaries() const { return summaries_; }
  size_t size() const { return summaries_.size(); }

  // loads object i of the index (throws on a missing or corrupt file).
  ObjectModel Load(size_t index) const;

  // a hash of the set's content (the index and every object file, not their paths): two
  // sets with equal hashes hold the same objects. Reads every file (about 0.1 s per 1,000
  // objects); throws naming a file that cannot be read.
  std::string ContentHash() const;

 private:
  std::filesystem::path dir_;
  std::vector<ObjectSummary> summaries_;
};

// writes an object file atomically, DIR/objects/NAME.msgpack.
void SaveObject(const std::filesystem::path& dir, const ObjectModel& object);
// reads an object file; throws with the file name and reason.
ObjectModel LoadObjectFile(const std::filesystem::path& file);
// summary of an object for the index.
ObjectSummary Summarize(const ObjectModel& object);
// writes DIR/objects.json atomically from the summaries (sorted by name).
void WriteIndex(const std::filesystem::path& dir, std::vector<ObjectSummary> summaries);

}  // namespace mechsearch
