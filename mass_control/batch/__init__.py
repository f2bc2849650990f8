"""The batch core: N scenarios, in calm water or a sea, stepped together as numpy arrays.

Each module is the array form of one scalar concept, transcribed operation by operation so
that every scenario of a batch follows the scalar offline loop (:mod:`mass_control.offline`)
to the last bit where numpy's arithmetic is IEEE's: ``model`` (Eq. 2-3), ``disturbance``
(Eq. 29), ``current`` (the current's Gauss-Markov processes), ``hull_loads`` (the sampled
waves, drift and wind), ``sea`` (both, held over each step), ``plant`` (RK4), ``laws`` (the
three laws), ``limits`` (saturation and rate limits), ``controller`` (each column's law
behind its limits, columns grouped by law), ``metrics`` (the run's metrics accumulated
sample by sample) and ``closed_loop`` (the loop, :func:`run_batch`). Arrays hold one
scenario per column: a 3-vector of N scenarios is (3, N), a state (6, N). Pure: no ROS.
"""
