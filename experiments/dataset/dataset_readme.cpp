#include "experiments/dataset/dataset_readme.hpp"

#include <sstream>

namespace posetriage::experiments::dataset {

std::string dataset_readme(const config::SceneConfig& config) {
  const int n = config.dataset.points;
  std::ostringstream os;
  os << R"(# posetriage dataset

Written by `posetriage generate`; validate it with `posetriage dataset check DIR`, join shards with
`posetriage dataset merge --out OUT DIR...`. The effective config is `config.yaml` (its hash is in
`dataset.json`, which also fixes seed, sample count and shard count: a folder never mixes runs).

## Layout

- `dataset.json` — identity: format, version, config_hash, seed, num_samples, shards, points.
- `manifest.json` — the identity plus config text, git revision, counts (per case, per object,
  rejected by reason) and one record per finished shard (file, sha256, counts); `complete` is true
  once every shard is in.
- `samples/shard-KKKK-of-MMMM.h5` — training samples of shard K (HDF5, layout below).
- `shards/shard-KKKK-of-MMMM.json` — the record of a finished shard.
- `bop/` — the BOP layout: `camera.json`, `models/obj_XXXXXX.ply` (millimetres) and
  `models/models_info.json`, and one scene folder per chunk under `bop/train/SSSSSS/` with `rgb/`,
  `depth/` (uint16; value x depth_scale = mm), `mask/` (whole object, occluders hidden),
  `mask_visib/` (`{im_id:06d}_{gt_id:06d}.png`), `scene_camera.json` (cam_K, depth_scale,
  cam_R_w2c, cam_t_w2c in mm), `scene_gt.json` (cam_R_m2c, cam_t_m2c in mm, obj_id; the target
  is gt 0) and `scene_gt_info.json` (bbox_obj, bbox_visib, px_count_all, px_count_valid,
  px_count_visib, visib_fract). Visibility comes from the ideal depth's labels, not from the
  sensor's depth with its dropouts; px_count_all counts the object's pixels with the occluder
  board hidden (other objects may still cover part of it; BOP renders each object alone).
- `.chunks/` — only while a shard runs: committed chunks. A killed run resumes from them.

## Sample i

Sample index i of seed S is the same whatever the shard split or worker count: its error case
and target object are drawn from its own random stream, as is everything the simulation draws.
Shard K of M holds the indices i with i % M == K. Indices whose scene cannot give a sample are
listed under `/rejected` with the reason. Only the BOP location (bop_scene_id = chunk x M + K,
bop_im_id) depends on the split.

## HDF5 layout (`samples/*.h5`)

n samples, N = )"
     << n << R"( points. Points float32 in the camera frame (OpenCV: x right, y down, z
forward), metres; poses float64 4 x 4 row-major, `T_a_b` maps frame b into frame a.

| dataset | type | shape | meaning |
| --- | --- | --- | --- |
| /samples/sample_index | uint64 | [n] | i |
| /samples/sample_seed | uint64 | [n] | the sample's scene-stream seed, from (S, i) |
| /samples/error_case | int8 | [n] | 0 none, 1 noise, 2 bad_init, 3 occlusion (attribute `labels`) |
| /samples/object_id | int32 | [n] | obj_id of the target (BOP models, /models) |
| /samples/scene_points | float32 | [n, N, 3] | P: the sensor's target crop without isolated points (dataset.isolated_radius), farthest point sampled to N |
| /samples/clean_points | float32 | [n, N, 3] | the same crop of the ideal depth, sampled to N (reconstruction target) |
| /samples/T_cam_object | float64 | [n, 4, 4] | ground truth |
| /samples/T_cam_object_init | float64 | [n, 4, 4] | the error case's initial hypothesis |
| /samples/T_cam_object_icp | float64 | [n, 4, 4] | plain point-to-point ICP on P from the hypothesis |
| /samples/metrics/fitness_1 | float64 | [n] | F at tau_1 of the ICP estimate |
| /samples/metrics/fitness_2 | float64 | [n] | F at tau_2 |
| /samples/metrics/rmse_inlier | float64 | [n] | RMSE of inliers within tau_3, m |
| /samples/metrics/d_model_scene | float64 | [n] | D(P_M -> P), m |
| /samples/metrics/d_scene_model | float64 | [n] | D(P -> P_M), m |
| /samples/metrics/chamfer | float64 | [n] | their sum, m |
| /samples/add, /samples/adds | float64 | [n] | ADD and ADD-S of the ICP estimate, m |
| /samples/adds_hypothesis | float64 | [n] | ADD-S of the initial hypothesis itself (no estimation), m |
| /samples/visible_fraction | float64 | [n] | target pixels visible / target pixels with occluders hidden |
| /samples/icp_converged | uint8 | [n] | 1 if ICP met its tolerances |
| /samples/icp_iterations | int32 | [n] | ICP update steps |
| /samples/crop_points | int32 | [n] | points in the target crop after removing isolated points, before sampling |
| /samples/artifact_pixels | int32 | [n] | noise case: pixels with structural errors |
| /samples/bop_scene_id, /samples/bop_im_id | int32 | [n] | the BOP image: bop/train/{scene:06d}/rgb/{im:06d}.png |
| /samples/grasp_outcome | int8 | [n] | with `dataset.grasp_labels`: the simulated arm's grasp with the ICP estimate: 0 success, 1 no grasp fits the object (not a label), 2 unreachable, 3 collision on approach, 4 empty gripper, 5 dropped, 6 no approach from above under the estimate; -1 not run |
| /samples/grasp_lift | float64 | [n] | m the object rose in that grasp |
| /rejected/sample_index | uint64 | [r] | indices without a sample |
| /rejected/reason | int8 | [r] | attribute `labels` names the reasons |
| /models/obj_XXXXXX | float32 | [)"
     << config.registration.model.points
     << R"(, 3] | model cloud P_M (object frame, m); attributes name, obj_id |

File attributes: format, version, config_hash, seed, shard, shards, num_samples.

Reading it in Python: `h5py.File(path)["samples/scene_points"][...]`.
)";
  return os.str();
}

}  // namespace posetriage::experiments::dataset
