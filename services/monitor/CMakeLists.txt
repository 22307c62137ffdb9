# pam-monitor: see monitor_app.cpp
