# Auto-loaded workflow profile for local runs (switch off with --workflow-profile none).
cores: all
rerun-triggers: [mtime, params, input, code]
printshellcmds: true
show-failed-logs: true
