#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
#
# make_scene.sh: an sml scene folder from one of Strecha's datasets (images/ and
# gt_dense_cameras/<image>.camera), with the COLMAP model triangulated by COLMAP from the
# ground-truth cameras and a mesh reconstructed from COLMAP's points with CGAL.
# See tools/real_scene/README.md.
set -euo pipefail
export LC_ALL=C  # '.' as the decimal point in $EPOCHREALTIME and awk

usage() {
  cat <<'EOF'
usage: make_scene.sh [options] DATASET_DIR SCENE_DIR

  DATASET_DIR  a Strecha dataset: DATASET_DIR/images/*.jpg and
               DATASET_DIR/gt_dense_cameras/<image>.camera
  SCENE_DIR    the sml scene folder to write (must not exist or be empty, unless --force)

options:
  --max-size N        downscale the copies in SCENE_DIR/images so that their larger side is at most
                      N pixels (aspect kept; default: full-size copies). The COLMAP model stays at
                      full resolution either way (sml scales the intrinsics to likelihood images of
                      a uniformly scaled size).
  --dataset NAME      name recorded in SCENE_DIR/scene_info.txt (default: basename of DATASET_DIR)
  --sift-max-size N   COLMAP's --SiftExtraction.max_image_size (default 3200: full resolution for
                      Strecha's 3072x2048 images; keypoints are in full-resolution pixels anyway)
  --sift-args "..."   more options for colmap feature_extractor (e.g.
                      "--SiftExtraction.peak_threshold 0.004 --SiftExtraction.max_num_features 16384")
  --match-args "..."  more options for colmap exhaustive_matcher
  --threads N         threads for COLMAP (default 2)
  --mesh-method M     afsr (default) or poisson, see points_to_mesh
  --mesh-args "..."   more options for points_to_mesh (e.g. "--trim 2 --min-track 3")
  --build-dir DIR     where points_to_mesh is built (default /tmp/sml_real_scene_build)
  --force             replace what this script writes in a non-empty SCENE_DIR
  -h, --help          this text

Writes SCENE_DIR/{mesh.ply, classes.txt, sparse/{cameras,images,points3D}.bin, images/,
scene_info.txt} and the intermediate files in SCENE_DIR/colmap/ (database.db, the known-pose
model known_poses/, the text export sparse_txt/, points.ply, logs/, timings.txt).
Requirements (Debian 12): colmap, cmake, g++, libcgal-dev, libeigen3-dev, python3-numpy,
python3-pil (only with --max-size).
EOF
}

die() { echo "make_scene.sh: $*" >&2; exit 1; }

max_size=""
dataset=""
sift_max_size=3200
threads=2
mesh_method=afsr
mesh_args=""
sift_args=""
match_args=""
build_dir=/tmp/sml_real_scene_build
force=0
positional=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --max-size) max_size="${2:?--max-size needs a value}"; shift 2 ;;
    --dataset) dataset="${2:?--dataset needs a value}"; shift 2 ;;
    --sift-max-size) sift_max_size="${2:?--sift-max-size needs a value}"; shift 2 ;;
    --threads) threads="${2:?--threads needs a value}"; shift 2 ;;
    --mesh-method) mesh_method="${2:?--mesh-method needs a value}"; shift 2 ;;
    --mesh-args) mesh_args="${2?--mesh-args needs a value}"; shift 2 ;;
    --sift-args) sift_args="${2?--sift-args needs a value}"; shift 2 ;;
    --match-args) match_args="${2?--match-args needs a value}"; shift 2 ;;
    --build-dir) build_dir="${2:?--build-dir needs a value}"; shift 2 ;;
    --force) force=1; shift ;;
    -h|--help) usage; exit 0 ;;
    -*) usage >&2; die "unknown option $1" ;;
    *) positional+=("$1"); shift ;;
  esac
done
[[ ${#positional[@]} -eq 2 ]] || { usage >&2; exit 2; }
dataset_dir="$(cd "${positional[0]}" && pwd)" || die "no folder ${positional[0]}"
scene="${positional[1]}"
[[ -z "$dataset" ]] && dataset="$(basename "$dataset_dir")"
for n in "$sift_max_size" "$threads" ${max_size:+"$max_size"}; do
  [[ "$n" =~ ^[1-9][0-9]*$ ]] || die "expected a positive integer, found '$n'"
done
[[ "$mesh_method" == poisson || "$mesh_method" == afsr ]] || die "--mesh-method: expected poisson or afsr"
[[ -d "$dataset_dir/images" && -d "$dataset_dir/gt_dense_cameras" ]] ||
  die "$dataset_dir: expected images/ and gt_dense_cameras/"

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
helper="$here/strecha_to_colmap.py"

# A python3 with numpy: the first python3 on PATH, else Debian's.
python=""
for p in "${PYTHON:-}" python3 /usr/bin/python3; do
  [[ -n "$p" ]] && command -v "$p" >/dev/null 2>&1 && "$p" -c 'import numpy' 2>/dev/null && { python="$p"; break; }
done
[[ -n "$python" ]] || die "no python3 with numpy (Debian: apt-get install python3-numpy)"
if [[ -n "$max_size" ]]; then
  "$python" -c 'import PIL' 2>/dev/null || die "--max-size needs PIL (Debian: apt-get install python3-pil)"
fi
command -v colmap >/dev/null || die "colmap not found (Debian: apt-get install colmap)"
command -v cmake >/dev/null || die "cmake not found (Debian: apt-get install cmake g++)"

if [[ -e "$scene" && -n "$(ls -A "$scene" 2>/dev/null)" ]]; then
  [[ $force -eq 1 ]] || die "$scene exists and is not empty (use --force to replace its contents)"
  rm -rf "$scene/colmap" "$scene/sparse" "$scene/images" "$scene/mesh.ply" "$scene/classes.txt" "$scene/scene_info.txt"
fi
mkdir -p "$scene"
scene="$(cd "$scene" && pwd)"
work="$scene/colmap"
logs="$work/logs"
mkdir -p "$logs" "$scene/sparse" "$scene/images"
: >"$work/timings.txt"

# step NAME COMMAND...: runs COMMAND with its output in logs/NAME.log, records its duration.
step() {
  local name="$1"; shift
  local start end
  start=$EPOCHREALTIME
  echo "== $name" >&2
  if ! "$@" >"$logs/$name.log" 2>&1; then
    tail -n 30 "$logs/$name.log" >&2
    die "step $name failed (log: $logs/$name.log)"
  fi
  end=$EPOCHREALTIME
  awk -v n="$name" -v a="$start" -v b="$end" 'BEGIN { printf "%s %.1f\n", n, b - a }' | tee -a "$work/timings.txt" >&2
}

# (0) points_to_mesh, built out of the repository.
build_mesher() {
  cmake -S "$here" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release && cmake --build "$build_dir" -j "$threads"
}
step build_points_to_mesh build_mesher
mesher="$build_dir/points_to_mesh"

# (a) Intrinsics groups: one COLMAP camera per distinct K (and size).
"$python" "$helper" groups "$dataset_dir/gt_dense_cameras" "$work/groups" >"$work/groups.txt"
missing=0
while read -r name; do
  [[ -f "$dataset_dir/images/$name" ]] || { echo "missing image $dataset_dir/images/$name" >&2; missing=1; }
done < <(cat "$work"/groups/group_*.txt)
[[ $missing -eq 0 ]] || die "some .camera files have no image"

# (b) COLMAP: features with the known intrinsics (PINHOLE, one camera per group), matching,
# then the known-pose model with the database's ids, then triangulation with the poses fixed.
db="$work/database.db"
rm -f "$db"
extract() {
  local list _w _h params
  while read -r _w _h params list; do
    # shellcheck disable=SC2086  # sift_args is a list of options
    colmap feature_extractor --database_path "$db" --image_path "$dataset_dir/images" \
      --image_list_path "$list" \
      --ImageReader.camera_model PINHOLE --ImageReader.single_camera 1 \
      --ImageReader.camera_params "$params" \
      --SiftExtraction.use_gpu 0 --SiftExtraction.num_threads "$threads" \
      --SiftExtraction.max_image_size "$sift_max_size" $sift_args || return 1
  done <"$work/groups.txt"
}
step feature_extractor extract
# shellcheck disable=SC2086  # match_args is a list of options
step exhaustive_matcher colmap exhaustive_matcher --database_path "$db" \
  --SiftMatching.use_gpu 0 --SiftMatching.num_threads "$threads" $match_args
step known_pose_model "$python" "$helper" model "$dataset_dir/gt_dense_cameras" "$db" "$work/known_poses"
step point_triangulator colmap point_triangulator --database_path "$db" --image_path "$dataset_dir/images" \
  --input_path "$work/known_poses" --output_path "$scene/sparse" \
  --Mapper.ba_refine_focal_length 0 --Mapper.ba_refine_principal_point 0 \
  --Mapper.ba_refine_extra_params 0 --Mapper.num_threads "$threads"
for f in cameras.bin images.bin points3D.bin; do
  [[ -f "$scene/sparse/$f" ]] || die "point_triangulator wrote no $scene/sparse/$f"
done
mkdir -p "$work/sparse_txt"
step model_converter_txt colmap model_converter --input_path "$scene/sparse" \
  --output_path "$work/sparse_txt" --output_type TXT
step model_converter_ply colmap model_converter --input_path "$scene/sparse" \
  --output_path "$work/points.ply" --output_type PLY
step model_analyzer colmap model_analyzer --path "$scene/sparse"
step check_ground_truth "$python" "$helper" check "$dataset_dir/gt_dense_cameras" "$work/sparse_txt"

# (c) The mesh.
# shellcheck disable=SC2086  # mesh_args is a list of options
step points_to_mesh "$mesher" --method "$mesh_method" $mesh_args "$work/sparse_txt" "$scene/mesh.ply"

# (d) classes.txt (sml's outdoor classes) and the images.
cat >"$scene/classes.txt" <<'EOF'
# index name r g b [orientation]
0 ground 128 64 128 up
1 wall 70 70 70 horizontal
2 vegetation 107 142 35
3 other 220 20 60
EOF
copy_images() {
  local name
  if [[ -z "$max_size" ]]; then
    while read -r name; do
      mkdir -p "$(dirname "$scene/images/$name")"
      cp "$dataset_dir/images/$name" "$scene/images/$name"
    done < <(cat "$work"/groups/group_*.txt)
  else
    cat "$work"/groups/group_*.txt | "$python" -c '
import os, sys
from PIL import Image
src, dst, m = sys.argv[1], sys.argv[2], int(sys.argv[3])
for name in sys.stdin.read().split("\n"):
    if not name:
        continue
    im = Image.open(os.path.join(src, name))
    w, h = im.size
    s = min(1.0, m / max(w, h))
    size = (max(1, round(w * s)), max(1, round(h * s)))
    os.makedirs(os.path.dirname(os.path.join(dst, name)), exist_ok=True)
    (im.resize(size, Image.LANCZOS) if size != (w, h) else im).save(os.path.join(dst, name), quality=95)
    print(name, w, h, "->", *size)
' "$dataset_dir/images" "$scene/images" "$max_size"
  fi
}
step copy_images copy_images

# Summary.
analyzer="$logs/model_analyzer.log"
grab() { grep -m1 "$1" "$analyzer" | sed 's/.*: *//' || true; }
read -r up_x up_y up_z up_spread < <("$python" "$helper" up "$dataset_dir/gt_dense_cameras")
mesh_faces=$(grep -m1 '^mesh_faces:' "$logs/points_to_mesh.log" | sed 's/.*: *//')
{
  echo "# sml scene made by tools/real_scene/make_scene.sh"
  echo "dataset: $dataset"
  echo "source: $dataset_dir"
  echo "colmap: $(colmap -h 2>/dev/null | head -n 1)"
  echo "registered_images: $(grab 'Registered images')"
  echo "points3D: $(grab 'Points:')"
  echo "observations: $(grab 'Observations:')"
  echo "mean_track_length: $(grab 'Mean track length:')"
  echo "mean_reprojection_error: $(grab 'Mean reprojection error:')"
  echo "sift_args: --SiftExtraction.max_image_size $sift_max_size $sift_args"
  echo "match_args: $match_args"
  echo "mesh_method: $mesh_method $mesh_args"
  echo "mesh_faces: $mesh_faces"
  echo "images: $(if [[ -z "$max_size" ]]; then echo "full-size copies"; else echo "downscaled to at most $max_size px (COLMAP model at full resolution)"; fi)"
  echo "up: $up_x $up_y $up_z (mean camera up axis; largest deviation of one camera ${up_spread} deg; sml --up $up_x $up_y $up_z)"
  echo "# seconds per step"
  sed 's/^/time_/' "$work/timings.txt"
} >"$scene/scene_info.txt"
cat "$scene/scene_info.txt"
