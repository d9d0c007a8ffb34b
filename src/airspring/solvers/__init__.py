"""The engines that integrate the nonlinear model: time marching of one suspension
(:mod:`.simulate`), many variants at once (:mod:`.batch`), the periodic steady state by marching
or harmonic balance (:mod:`.steady`, :mod:`.harmonic`) and the switching-valve suspension driven
by a controller (:mod:`.switching`)."""
