"""The engines that integrate the nonlinear model: time marching of one or many designs
(:mod:`.simulate`, on scipy's integrators or the compiled engine of :mod:`.compiled_march`), the
periodic steady state by marching or harmonic balance (:mod:`.steady`, :mod:`.harmonic` with its
collocation problem in :mod:`.collocation` and its Newton-Krylov solves in :mod:`.krylov`) and the
switching-valve suspension driven by a controller (:mod:`.switching`)."""
