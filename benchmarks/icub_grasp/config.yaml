# The learned models against ExtraTrees on real, camera-free tactile data: the iCub Grasp Dataset
# (benchmarks/icub_grasp/convert.py says where it comes from, its terms, and how it is converted).
#   python benchmarks/icub_grasp/convert.py <checkout>
#   snakemake --cores 2 --configfile benchmarks/icub_grasp/config.yaml
# Camera-free: phase 1 and the transfer runs are left out; the baseline and the references train.
dataset: icub_grasp
data:
  source: path
  path: data/raw/icub_grasp
  objects_file: data/raw/icub_grasp_import/objects.yaml
  objects: [empty_vitamin_water, med_vitamin_water, full_vitamin_water, empty_coke, med_coke,
            blue_bear, monkey_toy, book, lotion]
simulation:
  rate_hz: 10          # the model rate = the dataset's (declared) rate: no resampling
windows:
  length: 6            # slices; the shortest grasp kept has 7
  stride: 1
learning:
  seeds: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]
  strategies: [none, gru_none, trees]
  phase2:
    shape_loss: class  # the objects' classes have no order (docs/import.md)
    val_sequences_per_object: 2   # of the 14 training grasps per object
  references:
    gru: {patch_steps: 3}  # two patches per 6-slice window (the twin's 10 do not fit; not sized here)
robustness: null       # the robustness target simulates twins: not for recorded data
reproduce: reproduction
paper_dir: results/icub_grasp/paper
ablations:             # config files merge: every axis off
  alpha: []
  beta: []
  window: []
  strategy: []
  shape_loss: []
  modality: []
include_ablations_in_paper: false
include_data_efficiency_in_paper: false
