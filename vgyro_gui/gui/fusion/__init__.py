"""The Fusion tab: ``tab.FusionTab``, its parameter panel and tables, the plots of the paper's
figures, the results table, the HTML report and live fusion."""
