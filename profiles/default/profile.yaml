# Auto-loaded workflow profile for local runs (switch off with --workflow-profile none).
cores: all
rerun-triggers: [mtime, params, input, code]
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true                   # a killed run's half-written outputs are made again
