# packlab-gui (Qt 5 + VTK) arrives with issue 6.
