"""The batch core: N scenarios, in calm water or a sea, stepped together as columns.

Each module is the column form of one scalar concept, so that every scenario of a batch
follows the scalar offline loop (:mod:`mass_control.offline`) to the last bit where numpy's
arithmetic is IEEE's. ``plant`` (RK4 and Eq. 29), ``current`` (the current of each
scenario's own field), ``hull_loads`` (each scenario's step load), ``sea`` (both, held over
each step), ``sensors`` (the odometry through each scenario's sensor model) and
``controller`` (each column's law behind its limits) run the scalar code's own compiled
kernels in a compiled loop over the columns; ``metrics`` (the run's metrics accumulated
sample by sample) are numpy columns transcribed operation by operation; ``closed_loop`` is
the loop (:func:`run_batch`). Arrays hold one
scenario per column: a 3-vector of N scenarios is (3, N), a state (6, N). Pure: no ROS.
"""
