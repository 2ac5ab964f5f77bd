#!/usr/bin/env bash
# A set of real (not procedural) meshes for perception tests: the solid, single-object models
# of Debian's assimp-testmodels, each imported 4 times, its longest side 8-22 cm, each copy
# its own colour. Usage: tools/objects/make_real_mesh_set.sh OUT [MECHSEARCH]
# Left out: models that are several objects in one file (teapots.DAE), open shells
# (sphereWithHole.stl) and boxes (the rest are boxes, cubes or broken on purpose).
set -euo pipefail
out=${1:?usage: $0 OUT [path/to/mechsearch]}
bin=${2:-$(dirname "$0")/../../build/tools/mechsearch}
models=/usr/share/assimp/models
if [ ! -d "$models" ]; then
  echo "make_real_mesh_set: $models is missing (apt-get install assimp-testmodels)" >&2
  exit 1
fi
files=(
  OBJ/WusonOBJ.obj
  OBJ/spider.obj
  glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb
  glTF/CesiumMilkTruck/CesiumMilkTruck.gltf
  Collada/duck.dae
  BLEND/Suzanne_248.blend
  BLEND/HUMAN.blend
  MS3D/jeep1.ms3d
  3DS/fels.3ds
)
paths=()
for f in "${files[@]}"; do paths+=("$models/$f"); done
"$bin" objects import --no-cache --out "$out" --fit-size 0.08-0.22 --variants 4 --max-hulls 8 \
  "${paths[@]}"
