# placeholder: owned by the p-y library work
