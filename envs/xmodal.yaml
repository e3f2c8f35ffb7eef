# Conda environment for `snakemake --sdm conda`; pinned like pyproject.toml.
# The default run (`make reproduce`) uses the installed package and needs no conda.
name: xmodal
channels:
  - conda-forge
  - nodefaults
dependencies:
  - python=3.11
  - pip
  - pip:
      - torch==2.13.0
      - mujoco==4.0.0
      - opencv-python-headless==5.0.0.93
      - numpy==2.4.6
      - pandas==3.1.1
      - pyarrow==26.0.1
      - scipy==1.17.1
      - statsmodels==0.15.0
      - scikit-learn==1.9.1
      - seaborn==0.13.2
      - matplotlib==3.11.2
      - pyyaml==6.0.4
      - jsonschema==4.26.0
      - tabulate==0.10.0
      - filterpy==2.0.0
      - rosbags==0.11.9
      - dvc-s3==3.3.0
      - -e ../   # the xmodal package itself, relative to this file
