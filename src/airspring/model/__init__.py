"""The suspension model.

* Components and their assembly: the air spring with its A_s(z), V_s(z) laws or a measured table,
  reservoir, pipes, load (:mod:`.components`); the vehicle parts, wheel, damper, stops and
  levelling valve (:mod:`.vehicle`); the :class:`Suspension` and its static operating point
  (:mod:`.suspension`).
* The one model core (:mod:`.core`): a vectorised right-hand side with its analytic Jacobian,
  assembled from the rigs (:mod:`.rigs`: mass rig, stiffness rig, quarter car), the spring's
  geometry (:mod:`.geometry`), the chambers' and connections' laws, the force elements beside the
  spring (:mod:`.force_elements`: damper, stops) and the levelling valve (:mod:`.levelling`); its
  compiled form for the time-marching engine (:mod:`.compiled`, assembled in :mod:`.assembly`).
  The problem an engine solves, designs on a rig with their cores built once (:mod:`.problem`).
* The linear models: the paper's closed forms, eqs. 21-40 (:mod:`.linear`), what they share with
  the general model (:mod:`.ratios`: theta, the undamped frequencies, the transition point), the
  linearization of the core for any laws (:mod:`.linearize`, with the closed forms' interface in
  :mod:`.linear_general`), the linear quarter car (:mod:`.linear_quarter_car`) and every pipe's
  linear model as one result, ``airspring linear``'s (:mod:`.linear_result`).
* Where a run leaves the model's validity: pipe-flow regime, thermal regime, stroke (:mod:`.validity`)."""
