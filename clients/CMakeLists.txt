# Clients of drcmpc-service.
