"""Figures and texts built from the backend's answers: pure functions (numpy, plotly), no GUI handles."""
