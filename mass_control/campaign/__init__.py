"""Campaigns: many offline runs over laws, seeds and axes on Dask, with statistics and a
report (docs/campaigns.md). No ROS: the runs are the offline closed loop."""
