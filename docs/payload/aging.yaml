# Aging alone (docs/payload.md): the stored score decays at 0.05 1/s, no restart test.
expiry_rate: 0.05
