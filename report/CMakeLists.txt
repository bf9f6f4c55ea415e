# debrislab_report: metrics, claims check, HTML and PDF report.
