"""EWareNet: emotion-aware gait perception and intent forecasting for social robot navigation."""
__version__ = "0.1.0"
