# Expiry of the stored data (docs/payload.md): restart the selection when the window leaves the stored fit.
restart_threshold: 1e-3
