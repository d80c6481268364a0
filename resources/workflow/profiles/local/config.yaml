# snakemake --profile profiles/local: jobs on this machine, as many at once as it has cores.
cores: all
rerun-incomplete: true
keep-going: true
printshellcmds: true
