"""Ways of stepping a schedule, behind one interface (:mod:`.registry`): the Python loop
(:mod:`.python`), the C loop over FMUs (:mod:`.c_loop`), the fused CasADi rollout
(:mod:`.fused`); the start they share (:mod:`.start`) and the compile cache
(:mod:`.compiled`)."""
