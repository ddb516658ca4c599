# placeholder: owned by the beam work
