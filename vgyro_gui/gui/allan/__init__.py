"""The Allan tab: ``tab.AllanTab``, its controls (detrend, range, grid, units), the slope-fit panel
(ranges, overlays) and the exports."""
