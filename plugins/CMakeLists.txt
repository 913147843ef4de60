# Plugins (VEM protocol, DOH metrics) arrive with issues 3 and 4.
