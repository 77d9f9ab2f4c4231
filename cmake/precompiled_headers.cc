// Empty: the object libraries in PrecompiledHeaders.cmake exist only to own precompiled headers.
