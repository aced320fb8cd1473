experiment:
  push: {link: 'root_link, link: l_foot'}
