from xmodal.core.logs import run_step
from xmodal.sharing import write_manifest

sm = snakemake  # noqa: F821 (injected by Snakemake)
p = sm.params
run_step(sm.log[0], lambda: write_manifest(sm.output[0], p.config, ".", p.dataset, p.experiments, p.folders))
